#include "nbv/evaluation/metrics.hpp"

#include <cmath>
#include <deque>
#include <iterator>
#include <limits>
#include <stdexcept>

#include "nbv/core/error.hpp"
#include "nbv/map/ray_walker.hpp"
#include "walk_frame.hpp"

namespace nbv::evaluation {

using map::VoxelIndex;
using map::VoxelState;
using L = MapLayers;

namespace {

/// The metrics' evaluation.type names, written only here (evaluators() lists them from this table).
struct TypeEntry {
  Metric metric;
  const char* type;
  const char* description;
};
constexpr TypeEntry kTypes[] = {
    {Metric::OcclusionAware, "oa", "occlusion aware: every voxel's entropy weighted by the visibility along the ray, the reference code's P_v = prod P_o (Delmerico et al. 2018)"},
    {Metric::OcclusionAwarePaper, "oa_paper", "occlusion aware with the paper's visibility P_v = prod (1 - P_o)"},
    {Metric::UnobservedVoxel, "uv", "unobserved voxel: unknown voxels the rays reach, visibility weighted, the reference code's P_v (Delmerico et al. 2018)"},
    {Metric::UnobservedVoxelPaper, "uv_paper", "unobserved voxel with the paper's visibility P_v = prod (1 - P_o)"},
    {Metric::RearSideVoxel, "rsv", "rear side voxel: unknown voxels right behind an occupied one (Delmerico et al. 2018)"},
    {Metric::RearSideEntropy, "rse", "rear side entropy: the rear side voxels' entropy, visibility weighted, the reference code's P_v (Delmerico et al. 2018)"},
    {Metric::RearSideEntropyPaper, "rse_paper", "rear side entropy with the paper's visibility P_v = prod (1 - P_o)"},
    {Metric::ProximityCount, "pc", "proximity count: unknown voxels weighted by their closeness to occupied ones (Delmerico et al. 2018)"},
    {Metric::VasquezGomezAreaFactor, "vgaf", "Vasquez-Gomez area factor: balance of occupied and unknown area seen (Delmerico et al. 2018)"},
    {Metric::AverageEntropy, "ae", "average entropy: mean entropy of the voxels the rays traverse (Delmerico et al. 2018)"},
    {Metric::Frontier, "frontier", "frontier voxels (free next to unknown) the rays reach (ours)"},
};

}  // namespace

std::optional<Metric> metricFromType(const std::string& type) {
  for (const TypeEntry& e : kTypes)
    if (type == e.type) return e.metric;
  return std::nullopt;
}

std::vector<EvaluatorEntry> metricEvaluators() {
  std::vector<EvaluatorEntry> out;
  for (const TypeEntry& e : kTypes)
    out.push_back({e.type, e.description, true,
                   [m = e.metric](const EvaluationConfig& c, const sensor::CameraIntrinsics& camera) -> std::unique_ptr<ViewEvaluator> {
                     return std::make_unique<MetricEvaluator>(m, camera, c.pixel_stride, c.metric_thresholds);
                   }});
  return out;
}

std::string metricTypesText() {
  std::string out;
  const std::size_t n = std::size(kTypes);
  for (std::size_t i = 0; i < n; ++i) out += (i == 0 ? "" : i + 1 == n ? " or " : ", ") + std::string(kTypes[i].type);
  return out;
}

const char* typeName(Metric m) {
  for (const TypeEntry& e : kTypes)
    if (m == e.metric) return e.type;
  return "unknown";
}

double entropy(double p) {
  if (p <= 0.0 || p >= 1.0) return 0.0;
  return -p * std::log(p) - (1.0 - p) * std::log(1.0 - p);
}

double areaFactor(double x, double alpha) {
  // The reference's setCoefficients / areaFactorOccupied: two cubics meeting at (alpha, 1) with a
  // zero slope there, through (0, 0) and (1, 0).
  const double x2 = x * x, x3 = x2 * x;
  if (x <= alpha) {
    const double a2 = alpha * alpha;
    return -2.0 / (a2 * alpha) * x3 + 3.0 / a2 * x2;
  }
  const double m = alpha - 1.0, m3 = m * m * m;
  return -2.0 / m3 * x3 + (3.0 * alpha + 3.0) / m3 * x2 - 6.0 * alpha / m3 * x + (3.0 * alpha - 1.0) / m3;
}

namespace {

const VoxelIndex kSixSteps[6] = {VoxelIndex(1, 0, 0),  VoxelIndex(-1, 0, 0), VoxelIndex(0, 1, 0),
                                 VoxelIndex(0, -1, 0), VoxelIndex(0, 0, 1),  VoxelIndex(0, 0, -1)};

/// P_o of an exploration voxel: its log-odds, or the reference's prior when never observed.
double occupancy(const map::OccupancyMap& map, const VoxelIndex& idx, VoxelState st) {
  if (st != VoxelState::Unknown)
    if (const std::optional<float> l = map.logOdds(idx)) return 1.0 / (1.0 + std::exp(-static_cast<double>(*l)));
  return MetricConstants::kUnknownPrior;
}

/// Occupied / inside / never-observed flags of every filter voxel on the walk grid, and the
/// metrics' unknown and surface classes of the exploration voxels by their P_o.
void buildFlags(const map::OccupancyMap& map, const map::VoxelGrid& walk, const MetricThresholds& t, MapLayers& out) {
  const map::VoxelGrid& f = map.filterGrid();
  const map::VoxelGrid& e = map.explorationGrid();
  const VoxelState* dense = map.denseFilterStates();
  out.flags.assign(walk.count(), 0);
  for (int z = 0; z < f.dims.z(); ++z)
    for (int y = 0; y < f.dims.y(); ++y)
      for (int x = 0; x < f.dims.x(); ++x) {
        const VoxelIndex idx = f.min_index + VoxelIndex(x, y, z);
        const VoxelState st = dense ? dense[f.linear(idx)] : map.state(idx);
        std::uint8_t fl = st == VoxelState::Occupied ? L::kOccupied : 0;
        if (e.contains(idx)) {
          const double p = occupancy(map, idx, st);
          fl |= L::kInside | (st == VoxelState::Unknown ? L::kNever : 0);
          fl |= static_cast<std::uint8_t>(p > t.unknown_max ? L::kSurface : p >= t.unknown_min ? L::kUnknown : 0);
        }
        out.flags[walk.linear(idx)] = fl;
      }
}

/// P_o and H(P_o) of every exploration voxel (the unknown prior for unknown ones).
void buildProbabilities(const map::OccupancyMap& map, MapLayers& out) {
  const map::VoxelGrid& e = map.explorationGrid();
  const std::vector<VoxelState>& states = map.explorationStates();
  const std::size_t n = e.count();
  out.p_occ.resize(n);
  out.entropy.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double p = occupancy(map, e.fromLinear(i), states[i]);
    out.p_occ[i] = static_cast<float>(p);
    out.entropy[i] = static_cast<float>(entropy(p));
  }
}

/// kFrontier on free exploration voxels with an unknown exploration 6-neighbour.
void markFrontier(const map::OccupancyMap& map, const map::VoxelGrid& walk, MapLayers& out) {
  const map::VoxelGrid& e = map.explorationGrid();
  const std::vector<VoxelState>& states = map.explorationStates();
  out.has_frontier = true;
  for (std::size_t i = 0; i < e.count(); ++i) {
    if (states[i] != VoxelState::Free) continue;
    const VoxelIndex v = e.fromLinear(i);
    for (const VoxelIndex& s : kSixSteps) {
      const VoxelIndex u = v + s;
      if (e.contains(u) && states[e.linear(u)] == VoxelState::Unknown) {
        out.flags[walk.linear(v)] |= L::kFrontier;
        break;
      }
    }
  }
}

/// Occlusion distances: a multi-source breadth-first search from the occupied exploration voxels
/// through every voxel (the reference's occlusion rays pass known voxels too), 6-connected, so the
/// distance is the DDA step count of the reference's occDist.
void buildOcclusion(const map::OccupancyMap& map, const map::VoxelGrid& walk, MapLayers& out) {
  const map::VoxelGrid& e = map.explorationGrid();
  const std::vector<VoxelState>& states = map.explorationStates();
  const std::size_t n = e.count();
  const int max_steps = static_cast<int>(std::floor(MetricConstants::kOcclusionDistM / e.resolution_m + 1e-9));
  out.max_dist = 2.0 * MetricConstants::kOcclusionDistM / e.resolution_m;
  std::vector<std::uint8_t> dist(n, 0xff);
  std::deque<std::size_t> queue;
  for (std::size_t i = 0; i < n; ++i)
    if (states[i] == VoxelState::Occupied) {
      dist[i] = 0;
      queue.push_back(i);
    }
  while (!queue.empty()) {
    const std::size_t i = queue.front();
    queue.pop_front();
    if (dist[i] >= max_steps) continue;
    const VoxelIndex v = e.fromLinear(i);
    for (const VoxelIndex& s : kSixSteps) {
      const VoxelIndex u = v + s;
      if (!e.contains(u)) continue;
      const std::size_t j = e.linear(u);
      if (dist[j] != 0xff) continue;
      dist[j] = static_cast<std::uint8_t>(dist[i] + 1);
      queue.push_back(j);
    }
  }
  out.occ_dist.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i)
    if (states[i] == VoxelState::Unknown && dist[i] != 0xff && dist[i] > 0) {
      out.occ_dist[i] = dist[i];
      out.flags[walk.linear(e.fromLinear(i))] |= L::kOccluded;
    }
}

}  // namespace

MapLayers buildMapLayers(const map::OccupancyMap& map, const map::VoxelGrid& walk, const ContextNeeds& needs) {
  MapLayers out;
  buildFlags(map, walk, needs.thresholds, out);
  if (needs.probabilities) buildProbabilities(map, out);
  if (needs.frontier) markFrontier(map, walk, out);
  if (needs.occlusion) buildOcclusion(map, walk, out);
  return out;
}

namespace {

/// What a metric walk carries along: the walk-grid and exploration-grid linear indices (the latter
/// exact whenever the voxel is in the exploration grid) and the depth of the voxel's centre.
struct MetricCursor {
  static constexpr bool kHasKey = false;
  std::int64_t wl, el;
  double depth;
  std::int64_t dwl[4], del[4];
  double ddepth[4];
  void advance(int sel) {
    wl += dwl[sel];
    el += del[sel];
    depth += ddepth[sel];
  }
};

/// Per-ray state machines of the metrics, one struct each: voxel() for each measurement before the
/// end, endOccupied() for an end point in the exploration volume (a voxel of the map's Occupied),
/// endRay() once per ray that enters the walk (after endOccupied when there is one), missRay() for
/// a ray that misses the volume. value() is the view's gain. `f` are the voxel's MapLayers flags.
/// done() after a voxel() ends the ray's walk early: only when nothing the rest of the ray could
/// meet can change value() by a single bit, so the result is the full walk's.
struct Ray {
  const L& lay;
  void missRay() {}
  bool done() const { return false; }
};

/// Bounds for the visibility-weighted sums' early end. A term P_v H with H <= ln 2 (a float
/// entropy; 0.75 covers its rounding and the product's) is below half an ulp of a positive double
/// g once P_v * 0.75 < g * 2^-54 (ulp(g) > g * 2^-53), so g + term rounds back to g; P_v only falls
/// along a ray (each factor, P_o or 1 - P_o, is at most 1), so every later term is below it too.
constexpr double kMaxTermEntropy = 0.75;
constexpr double kHalfUlpFactor = 0x1p-54;
inline bool negligible(double bound, double g) { return bound < g * kHalfUlpFactor; }

/// The visibility P_v after a measurement of P_o = p: the reference code's P_v *= p, or the
/// paper's P_v *= 1 - p (metrics.hpp).
template <bool kPaper>
double seenThrough(double p) {
  return kPaper ? 1.0 - p : p;
}

/// Occlusion aware: sum over rays of sum_x P_v(x) H(x), the end point included.
template <bool kPaper>
struct OcclusionAware : Ray {
  double g = 0, pv = 1;
  void begin() { pv = 1; }
  void voxel(std::uint8_t, std::int64_t el) {
    g += pv * lay.entropy[el];
    pv *= seenThrough<kPaper>(lay.p_occ[el]);
  }
  void endOccupied(std::uint8_t f, std::int64_t el) { voxel(f, el); }
  void endRay() {}
  bool done() const { return negligible(pv * kMaxTermEntropy, g); }
  double value() const { return g; }
};

/// Unobserved voxel: P_v(x) H(x) for the x unknown to the metrics, the end point included (P_v
/// over every measurement before it).
template <bool kPaper>
struct UnobservedVoxel : Ray {
  double g = 0, pv = 1;
  void begin() { pv = 1; }
  void voxel(std::uint8_t f, std::int64_t el) {
    if (f & L::kUnknown) g += pv * lay.entropy[el];
    pv *= seenThrough<kPaper>(lay.p_occ[el]);
  }
  void endOccupied(std::uint8_t f, std::int64_t el) { voxel(f, el); }
  void endRay() {}
  bool done() const { return negligible(pv * kMaxTermEntropy, g); }
  double value() const { return g; }
};

/// Rear side voxel: 1 per ray whose end point is a surface (above the unknown band) right after an
/// unknown voxel, i.e. a surface the ray would see from its unobserved rear side.
struct RearSideVoxel : Ray {
  double g = 0;
  bool prev_unknown = false;
  void begin() { prev_unknown = false; }
  void voxel(std::uint8_t f, std::int64_t) { prev_unknown = (f & L::kUnknown) != 0; }
  void endOccupied(std::uint8_t f, std::int64_t) { g += prev_unknown && (f & L::kSurface) ? 1.0 : 0.0; }
  void endRay() {}
  double value() const { return g; }
};

/// Rear side entropy: for a ray ending on a surface (P_o above the unknown band, the reference's
/// isOccupied), P_v H summed over the run of unknown voxels directly before it (a known voxel
/// restarts the run) plus P_v H of the end point; other rays add nothing. The ray adds at most
/// run + (max_voxels + 1) P_v ln 2 (the run so far, or none after a restart, plus every voxel the
/// walk can still meet), done() once twice that is negligible.
template <bool kPaper>
struct RearSideEntropy : Ray {
  double max_voxels;  // voxels a ray can cross in the walk grid (dims x + y + z)
  double g = 0, pv = 1, run = 0;
  void begin() { pv = 1, run = 0; }
  void voxel(std::uint8_t f, std::int64_t el) {
    run = (f & L::kUnknown) ? run + pv * lay.entropy[el] : 0.0;
    pv *= seenThrough<kPaper>(lay.p_occ[el]);
  }
  void endOccupied(std::uint8_t f, std::int64_t el) {
    if (f & L::kSurface) g += run + pv * lay.entropy[el];
  }
  void endRay() {}
  bool done() const { return negligible(2.0 * (run + (max_voxels + 1.0) * pv * kMaxTermEntropy), g); }
  double value() const { return g; }
};

/// Proximity count: maxDist - occDist(x) for each occluded unknown voxel on the ray.
struct ProximityCount : Ray {
  double g = 0;
  void begin() {}
  void voxel(std::uint8_t f, std::int64_t el) {
    if (f & L::kOccluded) g += lay.max_dist - lay.occ_dist[el];
  }
  void endOccupied(std::uint8_t, std::int64_t) {}
  void endRay() {}
  double value() const { return g; }
};

/// Vasquez-Gomez area factor: each ray is registered once, at its first occplane (occluded,
/// never observed) voxel, or at its end point when that is a surface (above the unknown band),
/// which counts as "occupied" when the voxel before it was free (or never observed before any
/// known one: the space next to the sensor); every other ray, a ray that misses the exploration
/// volume included (the reference's void ray), is "unobserved". The gain is
/// f(occupied / all; 0.2) + f(occplane / all; 0.8) over all rays of the view.
/// The reference never resets its "no known voxel so far" flag between rays, so after the first
/// ray that meets a known voxel it treats leading unknown space as not free; we reset it per ray,
/// as its comment intends.
struct VasquezGomez : Ray {
  double occupied = 0, occplane = 0, unobserved = 0;
  bool registered = false, no_known = true, prev_free = true;
  void begin() { registered = false, no_known = true, prev_free = true; }
  void voxel(std::uint8_t f, std::int64_t) {
    if (registered) return;
    if (f & L::kNever) {
      if (f & L::kOccluded) {
        occplane += 1;
        registered = true;
      }
      prev_free = no_known && !registered;
      return;
    }
    no_known = false;
    prev_free = !(f & L::kUnknown);  // seen, but still in the unknown band: not free
  }
  void endOccupied(std::uint8_t f, std::int64_t) {
    if (registered || !(f & L::kSurface)) return;
    occupied += prev_free ? 1.0 : 0.0;
    registered = true;
  }
  void endRay() { unobserved += registered ? 0.0 : 1.0; }
  void missRay() { unobserved += 1; }
  bool done() const { return registered; }  // the rest of a registered ray is ignored
  double value() const {
    const double sum = occupied + occplane + unobserved;
    if (sum == 0) return 0;
    return areaFactor(occupied / sum, MetricConstants::kVgafOccupiedAlpha) +
           areaFactor(occplane / sum, MetricConstants::kVgafOccplaneAlpha);
  }
};

/// Average entropy: total H over total voxel count of the rays that end on an occupied voxel (the
/// end point included); rays that end on nothing are left out.
struct AverageEntropy : Ray {
  double total_h = 0, total_n = 0, h = 0, n = 0;
  void begin() { h = 0, n = 0; }
  void voxel(std::uint8_t, std::int64_t el) {
    h += lay.entropy[el];
    n += 1;
  }
  void endOccupied(std::uint8_t f, std::int64_t el) {
    voxel(f, el);
    total_h += h;
    total_n += n;
  }
  void endRay() {}
  double value() const { return total_n > 0 ? total_h / total_n : 0.0; }
};

/// Frontier: distinct frontier voxels (free, next to unknown) the rays reach, each once per view.
struct FrontierCount : Ray {
  std::vector<std::uint32_t>* stamp;
  std::uint32_t epoch;
  double g = 0;
  void begin() {}
  void voxel(std::uint8_t f, std::int64_t el) {
    if (!(f & L::kFrontier)) return;
    std::uint32_t& s = (*stamp)[static_cast<std::size_t>(el)];
    g += s != epoch ? 1.0 : 0.0;
    s = epoch;
  }
  void endOccupied(std::uint8_t, std::int64_t) {}
  void endRay() {}
  double value() const { return g; }
};

/// Thread-local per-view marks for FrontierCount (an epoch per evaluation, so no clearing).
struct FrontierScratch {
  std::vector<std::uint32_t> stamp;
  std::uint32_t epoch = 0;
  std::uint32_t begin(std::size_t n) {
    if (stamp.size() != n || ++epoch == std::numeric_limits<std::uint32_t>::max()) {
      stamp.assign(n, 0);
      epoch = 1;
    }
    return epoch;
  }
};

/// Voxels a ray can cross in the walk grid: one per face crossing, at most dims x + y + z.
double maxVoxels(const EvaluationContext& ctx) {
  const map::VoxelGrid& w = ctx.walkGrid();
  return static_cast<double>(w.dims.x()) + w.dims.y() + w.dims.z();
}

/// Casts every pixel ray of a view and feeds the metric `m`. Returns the DDA steps taken.
template <typename M>
std::size_t castRays(const EvaluationContext& ctx, const sensor::CameraIntrinsics& cam,
                     const std::vector<Vec3>& rays_C, const Isometry3& T_W_C, M& m) {
  const L& lay = *ctx.layers();
  const detail::WalkFrame frame(ctx, cam, T_W_C);
  const Mat3 R = T_W_C.linear();
  const double min_r = frame.min_r, max_r = frame.max_r;
  const std::uint8_t* flags = lay.flags.data();
  const std::uint64_t n_flags = lay.flags.size();
  std::size_t steps = 0;
  for (const Vec3& r_C : rays_C) {
    double t0, t1;  // the segment PerPixelEvaluator walks
    map::ray::Ray ray;
    MetricCursor c;
    if (!frame.start((R * r_C).normalized(), ray, c, t0, t1)) {
      m.missRay();
      continue;
    }
    m.begin();
    auto visit = [&](const MetricCursor& v) {
      ++steps;
      const std::uint8_t f = static_cast<std::uint64_t>(v.wl) < n_flags ? flags[v.wl] : 0;
      const bool measured = (f & L::kInside) && v.depth > min_r && v.depth <= max_r;
      if (f & L::kOccupied) {
        if (measured) m.endOccupied(f, v.el);
        return false;
      }
      if (!measured) return true;
      m.voxel(f, v.el);
      return !m.done();
    };
    if (visit(c)) map::ray::walk<map::ray::Bound::Entry>(ray, t1, c, visit);
    m.endRay();
  }
  return steps;
}

}  // namespace

MetricEvaluator::MetricEvaluator(Metric metric, const sensor::CameraIntrinsics& camera, int pixel_stride,
                                 MetricThresholds thresholds)
    : metric_(metric), thresholds_(thresholds), camera_(camera), counts_(camera) {
  camera_.validate("evaluation camera");
  if (pixel_stride < 1)
    throw InputError("", "evaluation.pixel_stride", "must be >= 1, got " + std::to_string(pixel_stride));
  rays_C_ = camera_.pixelRays(pixel_stride);
}

ContextNeeds MetricEvaluator::needs() const {
  ContextNeeds n;
  n.flags = true;
  n.thresholds = thresholds_;
  n.probabilities = metric_ == Metric::OcclusionAware || metric_ == Metric::OcclusionAwarePaper ||
                    metric_ == Metric::UnobservedVoxel || metric_ == Metric::UnobservedVoxelPaper ||
                    metric_ == Metric::RearSideEntropy || metric_ == Metric::RearSideEntropyPaper ||
                    metric_ == Metric::AverageEntropy;
  n.occlusion = metric_ == Metric::ProximityCount || metric_ == Metric::VasquezGomezAreaFactor;
  n.frontier = metric_ == Metric::Frontier;
  return n;
}

double MetricEvaluator::metricValue(const EvaluationContext& ctx, const Isometry3& T_W_C, std::size_t* ray_steps) const {
  const MapLayers* lay = ctx.layers();
  const ContextNeeds need = needs();
  if (!lay || (need.probabilities && lay->p_occ.empty()) || (need.occlusion && lay->occ_dist.empty()) ||
      (need.frontier && !lay->has_frontier))
    throw std::logic_error("evaluation '" + name() + "': the context was built without the layers it needs "
                           "(EvaluationContext(map, evaluator.needs()))");
  std::size_t steps = 0;
  double value = 0;
  auto run = [&](auto m) {
    steps = castRays(ctx, camera_, rays_C_, T_W_C, m);
    value = m.value();
  };
  switch (metric_) {
    case Metric::OcclusionAware: run(OcclusionAware<false>{{*lay}}); break;
    case Metric::OcclusionAwarePaper: run(OcclusionAware<true>{{*lay}}); break;
    case Metric::UnobservedVoxel: run(UnobservedVoxel<false>{{*lay}}); break;
    case Metric::UnobservedVoxelPaper: run(UnobservedVoxel<true>{{*lay}}); break;
    case Metric::RearSideVoxel: run(RearSideVoxel{{*lay}}); break;
    case Metric::RearSideEntropy: run(RearSideEntropy<false>{{*lay}, maxVoxels(ctx)}); break;
    case Metric::RearSideEntropyPaper: run(RearSideEntropy<true>{{*lay}, maxVoxels(ctx)}); break;
    case Metric::ProximityCount: run(ProximityCount{{*lay}}); break;
    case Metric::VasquezGomezAreaFactor: run(VasquezGomez{{*lay}}); break;
    case Metric::AverageEntropy: run(AverageEntropy{{*lay}}); break;
    case Metric::Frontier: {
      thread_local FrontierScratch scratch;
      const std::uint32_t epoch = scratch.begin(ctx.explorationGrid().count());
      run(FrontierCount{{*lay}, &scratch.stamp, epoch});
      break;
    }
  }
  if (ray_steps) *ray_steps = steps;
  return value;
}

ViewEvaluation MetricEvaluator::evaluate(const EvaluationContext& ctx, const Isometry3& T_W_C) const {
  ViewEvaluation out = counts_.evaluate(ctx, T_W_C);
  std::size_t steps = 0;
  out.metric = metricValue(ctx, T_W_C, &steps);
  out.ray_steps += steps;
  out.rays_cast += rays_C_.size();  // Algorithm 1's rays and the metric's
  return out;
}

}  // namespace nbv::evaluation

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
    {Metric::OcclusionAware, "oa", "occlusion aware: unknown voxels weighted by the visibility along the ray (Delmerico et al. 2018)"},
    {Metric::UnobservedVoxel, "uv", "unobserved voxel: unknown voxels the rays reach (Delmerico et al. 2018)"},
    {Metric::RearSideVoxel, "rsv", "rear side voxel: unknown voxels right behind an occupied one (Delmerico et al. 2018)"},
    {Metric::RearSideEntropy, "rse", "rear side entropy: the rear side voxels' entropy, visibility weighted (Delmerico et al. 2018)"},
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
                     return std::make_unique<MetricEvaluator>(m, camera, c.pixel_stride);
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

/// Occupied / inside / unknown flags of every filter voxel, on the walk grid.
void buildFlags(const map::OccupancyMap& map, const map::VoxelGrid& walk, MapLayers& out) {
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
        if (e.contains(idx)) fl |= L::kInside | (st == VoxelState::Unknown ? L::kUnknown : 0);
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
    double p = MetricConstants::kUnknownPrior;
    if (states[i] != VoxelState::Unknown)
      if (const std::optional<float> l = map.logOdds(e.fromLinear(i))) p = 1.0 / (1.0 + std::exp(-static_cast<double>(*l)));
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
  buildFlags(map, walk, out);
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
/// end, endOccupied() for an occupied end point in the exploration volume, endRay() once per ray
/// (after endOccupied when there is one). value() is the view's gain.
struct Ray {
  const L& lay;
};

/// Occlusion aware: sum over rays of sum_x P_v(x) H(x), the end point included.
struct OcclusionAware : Ray {
  double g = 0, pv = 1;
  void begin() { pv = 1; }
  void voxel(std::uint8_t, std::int64_t el) {
    g += pv * lay.entropy[el];
    pv *= 1.0 - lay.p_occ[el];
  }
  void endOccupied(std::int64_t el) { voxel(0, el); }
  void endRay() {}
  double value() const { return g; }
};

/// Unobserved voxel: P_v(x) H(x) for the unknown x only (P_v over every measurement before it).
struct UnobservedVoxel : Ray {
  double g = 0, pv = 1;
  void begin() { pv = 1; }
  void voxel(std::uint8_t f, std::int64_t el) {
    if (f & L::kUnknown) g += pv * lay.entropy[el];
    pv *= 1.0 - lay.p_occ[el];
  }
  void endOccupied(std::int64_t) {}
  void endRay() {}
  double value() const { return g; }
};

/// Rear side voxel: 1 per ray whose occupied end point comes right after an unknown voxel, i.e. a
/// surface the ray would see from its unobserved rear side.
struct RearSideVoxel : Ray {
  double g = 0;
  bool prev_unknown = false;
  void begin() { prev_unknown = false; }
  void voxel(std::uint8_t f, std::int64_t) { prev_unknown = (f & L::kUnknown) != 0; }
  void endOccupied(std::int64_t) { g += prev_unknown ? 1.0 : 0.0; }
  void endRay() {}
  double value() const { return g; }
};

/// Rear side entropy: for a ray ending on an occupied voxel, P_v H summed over the run of unknown
/// voxels directly before it (a known voxel restarts the run) plus P_v H of the end point; rays
/// that end on nothing add nothing.
struct RearSideEntropy : Ray {
  double g = 0, pv = 1, run = 0;
  void begin() { pv = 1, run = 0; }
  void voxel(std::uint8_t f, std::int64_t el) {
    run = (f & L::kUnknown) ? run + pv * lay.entropy[el] : 0.0;
    pv *= 1.0 - lay.p_occ[el];
  }
  void endOccupied(std::int64_t el) { g += run + pv * lay.entropy[el]; }
  void endRay() {}
  double value() const { return g; }
};

/// Proximity count: maxDist - occDist(x) for each occluded unknown voxel on the ray.
struct ProximityCount : Ray {
  double g = 0;
  void begin() {}
  void voxel(std::uint8_t f, std::int64_t el) {
    if (f & L::kOccluded) g += lay.max_dist - lay.occ_dist[el];
  }
  void endOccupied(std::int64_t) {}
  void endRay() {}
  double value() const { return g; }
};

/// Vasquez-Gomez area factor: each ray is registered once, at its first occplane (occluded
/// unknown) voxel, or at its occupied end point, which counts as "occupied" when the voxel before
/// it was free (or an unknown voxel before any known one: the space next to the sensor), or else
/// as "unobserved" at its end. The gain is f(occupied / all; 0.2) + f(occplane / all; 0.8).
/// The reference never resets its "no known voxel so far" flag between rays, so after the first
/// ray that meets a known voxel it treats leading unknown space as not free; we reset it per ray,
/// as its comment intends.
struct VasquezGomez : Ray {
  double occupied = 0, occplane = 0, unobserved = 0;
  bool registered = false, no_known = true, prev_free = true;
  void begin() { registered = false, no_known = true, prev_free = true; }
  void voxel(std::uint8_t f, std::int64_t) {
    if (registered) return;
    if (f & L::kUnknown) {
      if (f & L::kOccluded) {
        occplane += 1;
        registered = true;
      }
      prev_free = no_known && !registered;
      return;
    }
    no_known = false;
    prev_free = true;  // a free voxel (occupied ones end the ray)
  }
  void endOccupied(std::int64_t) {
    if (registered) return;
    occupied += prev_free ? 1.0 : 0.0;
    registered = true;
  }
  void endRay() { unobserved += registered ? 0.0 : 1.0; }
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
  void endOccupied(std::int64_t el) {
    voxel(0, el);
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
  void endOccupied(std::int64_t) {}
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
    if (!frame.start((R * r_C).normalized(), ray, c, t0, t1)) continue;
    m.begin();
    auto visit = [&](const MetricCursor& v) {
      ++steps;
      const std::uint8_t f = static_cast<std::uint64_t>(v.wl) < n_flags ? flags[v.wl] : 0;
      const bool measured = (f & L::kInside) && v.depth > min_r && v.depth <= max_r;
      if (f & L::kOccupied) {
        if (measured) m.endOccupied(v.el);
        return false;
      }
      if (measured) m.voxel(f, v.el);
      return true;
    };
    if (visit(c)) map::ray::walk<map::ray::Bound::Entry>(ray, t1, c, visit);
    m.endRay();
  }
  return steps;
}

}  // namespace

MetricEvaluator::MetricEvaluator(Metric metric, const sensor::CameraIntrinsics& camera, int pixel_stride)
    : metric_(metric), camera_(camera), counts_(camera) {
  camera_.validate("evaluation camera");
  if (pixel_stride < 1)
    throw InputError("", "evaluation.pixel_stride", "must be >= 1, got " + std::to_string(pixel_stride));
  for (int v = 0; v < camera_.height; v += pixel_stride)
    for (int u = 0; u < camera_.width; u += pixel_stride) rays_C_.push_back(camera_.pixelRay(u + 0.5, v + 0.5));
}

ContextNeeds MetricEvaluator::needs() const {
  ContextNeeds n;
  n.flags = true;
  n.probabilities = metric_ == Metric::OcclusionAware || metric_ == Metric::UnobservedVoxel ||
                    metric_ == Metric::RearSideEntropy || metric_ == Metric::AverageEntropy;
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
    case Metric::OcclusionAware: run(OcclusionAware{{*lay}}); break;
    case Metric::UnobservedVoxel: run(UnobservedVoxel{{*lay}}); break;
    case Metric::RearSideVoxel: run(RearSideVoxel{{*lay}}); break;
    case Metric::RearSideEntropy: run(RearSideEntropy{{*lay}}); break;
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

#include "nbv/evaluation/view_evaluator.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>

#include "nbv/core/error.hpp"
#include "nbv/core/parallel.hpp"
#include "nbv/evaluation/coarse_summary.hpp"
#include "nbv/evaluation/metrics.hpp"
#include "walk_frame.hpp"

namespace nbv::evaluation {

using map::VoxelIndex;
using map::VoxelState;

ViewEvaluator::~ViewEvaluator() = default;

namespace {
bool sameGrid(const map::VoxelGrid& a, const map::VoxelGrid& b) {
  return a.min_index == b.min_index && a.dims == b.dims && a.resolution_m == b.resolution_m;
}
}  // namespace

EvaluationContext::EvaluationContext(const map::OccupancyMap& map, const ContextNeeds& needs)
    : EvaluationContext(map, map::UnknownSet::of(map), needs) {}

EvaluationContext::EvaluationContext(const map::OccupancyMap& map, const map::UnknownSet& unknown,
                                     const ContextNeeds& needs, const NoReturnSpace* no_return)
    : map_(&map), dense_(map.denseFilterStates()), exploration_grid_(map.explorationGrid()),
      filter_grid_(map.filterGrid()), no_return_(no_return) {
  const map::VoxelGrid& g = map.explorationGrid();
  if (no_return && !sameGrid(no_return->filterGrid(), map.filterGrid()))
    throw std::logic_error("evaluation: the no-return space was built on another filter grid than the map's");
  if (g.count() >= 0xffffffffULL)
    throw InputError("evaluation: exploration grid of " + std::to_string(g.count()) +
                     " voxels exceeds the 32-bit index this evaluator uses");
  const std::size_t n = unknown.size();
  unknown_linear_.reserve(n);
  cx_.reserve(n);
  cy_.reserve(n);
  cz_.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    const Vec3& c = unknown.centres[k];
    unknown_linear_.push_back(static_cast<std::uint32_t>(unknown.linear[k]));
    cx_.push_back(static_cast<float>(c.x()));
    cy_.push_back(static_cast<float>(c.y()));
    cz_.push_back(static_cast<float>(c.z()));
  }
  // Occupied voxels of the filter volume outside the exploration grid (they occlude, paper 3.5).
  const map::VoxelGrid& f = map.filterGrid();
  walk_grid_ = f;
  walk_grid_.min_index -= VoxelIndex::Constant(2);
  walk_grid_.dims += VoxelIndex::Constant(4);
  if (dense_) walk_codes_.assign(walk_grid_.count(), kWalkNothing);
  VoxelIndex lo = VoxelIndex::Constant(std::numeric_limits<int>::max());
  VoxelIndex hi = VoxelIndex::Constant(std::numeric_limits<int>::min());
  bool any = false;
  for (int z = 0; z < f.dims.z(); ++z)
    for (int y = 0; y < f.dims.y(); ++y) {
      const std::size_t row = static_cast<std::size_t>(f.dims.x()) *
                              (static_cast<std::size_t>(y) + static_cast<std::size_t>(f.dims.y()) * static_cast<std::size_t>(z));
      const std::size_t walk_row = dense_ ? walk_grid_.linear(f.min_index + VoxelIndex(0, y, z)) : 0;
      for (int x = 0; x < f.dims.x(); ++x) {
        const VoxelIndex idx = f.min_index + VoxelIndex(x, y, z);
        const VoxelState st = dense_ ? dense_[row + static_cast<std::size_t>(x)] : map.state(idx);
        if (st == VoxelState::Occupied && dense_) walk_codes_[walk_row + static_cast<std::size_t>(x)] = kWalkOccupied;
        if (st == VoxelState::Unknown && dense_ && no_return && !g.contains(idx))
          walk_codes_[walk_row + static_cast<std::size_t>(x)] =
              static_cast<std::uint8_t>(kWalkOutsideUnknown | (no_return->contains(idx) ? kWalkNoReturn : 0));
        if (st != VoxelState::Occupied || g.contains(idx)) continue;
        lo = lo.cwiseMin(idx);
        hi = hi.cwiseMax(idx);
        any = true;
      }
    }
  if (any) outside_occluders_ = Aabb{lo.cast<double>() * f.resolution_m, (hi + VoxelIndex::Ones()).cast<double>() * f.resolution_m};
  if (dense_)
    for (const VoxelIndex& v : unknown.voxels)
      walk_codes_[walk_grid_.linear(v)] =
          static_cast<std::uint8_t>(kWalkUnknown | (no_return && no_return->contains(v) ? kWalkNoReturn : 0));
  if (needs.any()) layers_ = std::make_shared<const MapLayers>(buildMapLayers(map, walk_grid_, needs));
}

EvaluationContext EvaluationContext::coarsened(const CoarseSummary& summary) const {
  if (layers_) throw std::logic_error("EvaluationContext::coarsened: a context with metric layers");
  if (!sameGrid(coarsenGrid(filter_grid_, summary.factor()), summary.filterGrid()) || factor_ != 1)
    throw std::logic_error("EvaluationContext::coarsened: a summary of another map");
  EvaluationContext c;
  c.map_ = map_;
  c.no_return_ = no_return_;
  c.factor_ = summary.factor();
  c.exploration_grid_ = summary.explorationGrid();
  c.filter_grid_ = summary.filterGrid();
  c.walk_grid_ = c.filter_grid_;
  c.walk_grid_.min_index -= VoxelIndex::Constant(2);
  c.walk_grid_.dims += VoxelIndex::Constant(4);
  c.walk_codes_.assign(c.walk_grid_.count(), kWalkNothing);
  const map::VoxelGrid& cf = c.filter_grid_;
  const std::vector<CoarseSummary::Cell>& cells = summary.cells();
  std::size_t lin = 0;
  for (int z = 0; z < cf.dims.z(); ++z)
    for (int y = 0; y < cf.dims.y(); ++y) {
      std::uint8_t* row = c.walk_codes_.data() + c.walk_grid_.linear(cf.min_index + VoxelIndex(0, y, z));
      for (int x = 0; x < cf.dims.x(); ++x, ++lin) {
        const CoarseSummary::Cell& cell = cells[lin];
        if (cell.occupied)
          row[x] = kWalkOccupied;
        else
          row[x] = static_cast<std::uint8_t>((cell.unknown_inside ? kWalkUnknown : 0) |
                                             (no_return_ && cell.unknown_outside ? kWalkOutsideUnknown : 0));
      }
    }
  // A cell is in the no-return space when one of its unknown voxels is.
  if (no_return_)
    for (std::uint32_t i : no_return_->indices()) {
      const VoxelIndex v = filter_grid_.fromLinear(i);
      if (summary.fineState(v) != VoxelState::Unknown) continue;
      std::uint8_t& code = c.walk_codes_[c.walk_grid_.linear(coarseCell(v, c.factor_))];
      if (code != kWalkOccupied && code != kWalkNothing) code |= kWalkNoReturn;
    }
  const map::VoxelGrid& ce = c.exploration_grid_;
  for (int z = 0; z < ce.dims.z(); ++z)
    for (int y = 0; y < ce.dims.y(); ++y)
      for (int x = 0; x < ce.dims.x(); ++x) {
        const VoxelIndex v = ce.min_index + VoxelIndex(x, y, z);
        const CoarseSummary::Cell cell = summary.cell(v);
        if (!cell.unknown_inside || cell.occupied) continue;
        const Vec3 p = ce.center(v);
        c.unknown_linear_.push_back(static_cast<std::uint32_t>(ce.linear(v)));
        c.cx_.push_back(static_cast<float>(p.x()));
        c.cy_.push_back(static_cast<float>(p.y()));
        c.cz_.push_back(static_cast<float>(p.z()));
      }
  c.summary_ = &summary;
  if (outside_occluders_) {
    // Grown to whole coarse cells: every coarse cell with an occupied voxel outside the grid.
    const double r = cf.resolution_m;
    c.outside_occluders_ = Aabb{(outside_occluders_->min / r).array().floor().matrix() * r,
                                (outside_occluders_->max / r).array().ceil().matrix() * r};
  }
  return c;
}

std::uint32_t EvaluationContext::fineUnknown(const VoxelIndex& cell) const {
  if (!exploration_grid_.contains(cell)) return 0;
  if (summary_) return summary_->cell(cell).unknown_inside;
  return std::binary_search(unknown_linear_.begin(), unknown_linear_.end(),
                            static_cast<std::uint32_t>(exploration_grid_.linear(cell)))
             ? 1u
             : 0u;
}

namespace detail {

/// Per-evaluation scratch, one per evaluation running at a time (ScratchPool). stamp[e] (exploration-grid linear index) is
/// >= 2 * epoch when voxel e was visited in the current evaluation and == 2 * epoch + 1 when it
/// was also registered as expected-to-be-known; a new evaluation only increments the epoch, so
/// each candidate costs O(frustum voxels + ray steps), not O(grid).
/// The walks write without branches: stamp has kSpareSlots extra slots at the end that take the
/// writes of steps on other voxels (in turn, so consecutive steps do not wait for each other's
/// store), and registrations are appended to reg_key / reg_post (sized ahead for
/// the longest possible ray) and become the ViewEvaluation's vectors at the end.
struct Scratch {
  static constexpr std::size_t kSpareSlots = 8;
  std::vector<std::uint32_t> stamp;
  std::uint32_t epoch = 0;
  std::vector<std::uint64_t> keys, tmp;
  std::vector<std::int64_t> reg_key;  // EvalCursor::key of each registered voxel, in order
  std::vector<std::uint8_t> reg_post;  // 1: posterior, 0: first
  std::size_t n_reg = 0;

  std::uint32_t begin(std::size_t n_voxels) {
    const std::size_t n = n_voxels + kSpareSlots;
    n_reg = 0;
    if (stamp.size() != n) {
      stamp.assign(n, 0);
      epoch = 0;
    }
    if (++epoch >= 0x7ffffff0u) {
      std::fill(stamp.begin(), stamp.end(), 0);
      epoch = 1;
    }
    return 2 * epoch;
  }
};

/// The scratch of one EvaluationContext's evaluations: a Scratch per evaluation running at a
/// time, reused by the next, freed with the context. Thread-local scratch lived as long as the
/// threads: at 10 mm its sort keys and stamps were 155 MB through every move and checkpoint
/// (docs/BENCHMARKS.md), when no evaluation runs.
struct ScratchPool {
  std::mutex mutex;
  std::vector<std::unique_ptr<Scratch>> idle;
};

std::shared_ptr<ScratchPool> makeScratchPool() { return std::make_shared<ScratchPool>(); }

}  // namespace detail

std::size_t EvaluationContext::scratchBytes() const {
  std::lock_guard<std::mutex> lock(scratch_->mutex);
  std::size_t bytes = 0;
  for (const auto& s : scratch_->idle)
    bytes += s->stamp.capacity() * sizeof(std::uint32_t) + (s->keys.capacity() + s->tmp.capacity()) * sizeof(std::uint64_t) +
             s->reg_key.capacity() * sizeof(std::int64_t) + s->reg_post.capacity();
  return bytes;
}

namespace {

using detail::Scratch;

/// A Scratch of `ctx`'s pool for one evaluation, given back at the end of it.
class ScratchLease {
 public:
  explicit ScratchLease(const EvaluationContext& ctx) : pool_(ctx.scratchPool()) {
    std::lock_guard<std::mutex> lock(pool_.mutex);
    if (pool_.idle.empty()) {
      s_ = std::make_unique<Scratch>();
    } else {
      s_ = std::move(pool_.idle.back());
      pool_.idle.pop_back();
    }
  }
  ~ScratchLease() {
    std::lock_guard<std::mutex> lock(pool_.mutex);
    pool_.idle.push_back(std::move(s_));
  }
  ScratchLease(const ScratchLease&) = delete;
  ScratchLease& operator=(const ScratchLease&) = delete;
  Scratch& operator*() { return *s_; }

 private:
  detail::ScratchPool& pool_;
  std::unique_ptr<Scratch> s_;
};


/// Makes room for `more` registrations after the current ones.
void reserveRegistrations(Scratch& s, std::size_t more) {
  if (s.reg_key.size() < s.n_reg + more) {
    s.reg_key.resize(2 * (s.n_reg + more));
    s.reg_post.resize(2 * (s.n_reg + more));
  }
}

/// LSD radix sort of 64-bit keys, 8-bit digits, skipping digits shared by all keys.
void radixSort(std::vector<std::uint64_t>& keys, std::vector<std::uint64_t>& tmp) {
  const std::size_t n = keys.size();
  if (n < 256) {
    std::sort(keys.begin(), keys.end());
    return;
  }
  std::array<std::array<std::uint32_t, 256>, 8> hist{};
  for (std::uint64_t k : keys)
    for (int d = 0; d < 8; ++d) ++hist[d][(k >> (8 * d)) & 0xff];
  tmp.resize(n);
  for (int d = 0; d < 8; ++d) {
    auto& h = hist[d];
    if (h[(keys[0] >> (8 * d)) & 0xff] == n) continue;  // all keys share this digit
    std::uint32_t sum = 0;
    for (auto& c : h) {
      const std::uint32_t v = c;
      c = sum;
      sum += v;
    }
    for (std::uint64_t k : keys) tmp[h[(k >> (8 * d)) & 0xff]++] = k;
    keys.swap(tmp);
  }
}

/// Walk policy of Algorithm 1: every unknown exploration voxel passed is marked visited, and the
/// walk goes on past occupied voxels (marking, no longer registering).
struct MarkVisitedWalkOn {
  static constexpr bool kMarkVisited = true;
};
/// Walk policy of the per-pixel reference: nothing is marked, the walk stops at the first occupied
/// voxel.
struct StopAtOccupied {
  static constexpr bool kMarkVisited = false;
};

/// What a walk carries along, advanced by the walker's axis selector: the linear index on the
/// context's walk grid, the exploration-grid linear index (exact whenever the voxel is in the
/// exploration grid), the voxel key packed in 21-bit fields, and the depth of the voxel's centre
/// (accumulated step by step, as it always was, so depths round the same).
struct EvalCursor {
  static constexpr bool kHasKey = true;
  static constexpr std::int64_t kKeyBias = std::int64_t(1) << 20;
  std::int64_t wl, el, key;
  double depth;
  std::int64_t dwl[4], del[4], dkey[4];
  double ddepth[4];
  void advance(int sel) {
    wl += dwl[sel];
    el += del[sel];
    key += dkey[sel];
    depth += ddepth[sel];
  }
  VoxelIndex voxel() const {
    constexpr std::int64_t m = (std::int64_t(1) << 21) - 1;
    return VoxelIndex(static_cast<int>((key & m) - kKeyBias), static_cast<int>(((key >> 21) & m) - kKeyBias),
                      static_cast<int>(((key >> 42) & m) - kKeyBias));
  }
};

/// Voxel source: the context's walk codes (maps with dense states).
struct WalkCodes {
  const std::uint8_t* codes;
  std::uint64_t n;
  std::uint8_t operator()(const EvalCursor& c) const {
    return static_cast<std::uint64_t>(c.wl) < n ? codes[c.wl] : EvaluationContext::kWalkNothing;
  }
};

/// Voxel source: map.state(idx) per voxel of the filter volume (backends without dense states, and
/// the benchmark of Algorithm 1 on octomap::OcTree).
struct StateQueries {
  const map::OccupancyMap* map;
  const map::VoxelGrid* filter;
  const map::VoxelGrid* exploration;
  const NoReturnSpace* no_return;
  std::uint8_t operator()(const EvalCursor& c) const {
    const VoxelIndex v = c.voxel();
    // Outside the filter volume a voxel is unknown, neither counted nor occluding.
    if (!filter->contains(v)) return EvaluationContext::kWalkNothing;
    const VoxelState st = map->state(v);
    if (st == VoxelState::Occupied) return EvaluationContext::kWalkOccupied;
    if (st != VoxelState::Unknown) return EvaluationContext::kWalkNothing;
    const bool inside = exploration->contains(v);
    // Unknown outside the exploration volume: only a return prediction reads it.
    if (!no_return) return inside ? EvaluationContext::kWalkUnknown : EvaluationContext::kWalkNothing;
    return static_cast<std::uint8_t>((inside ? EvaluationContext::kWalkUnknown : EvaluationContext::kWalkOutsideUnknown) |
                                     (no_return->contains(v) ? EvaluationContext::kWalkNoReturn : 0));
  }
};

WalkCodes walkCodes(const EvaluationContext& ctx) { return WalkCodes{ctx.walkCodes().data(), ctx.walkCodes().size()}; }
StateQueries stateQueries(const EvaluationContext& ctx) {
  return StateQueries{&ctx.map(), &ctx.filterGrid(), &ctx.explorationGrid(), ctx.noReturnSpace()};
}

/// Geometry shared by the walks of one evaluation (WalkFrame, also the metrics'), and the return
/// prediction's: the no-return space, if any, and the filter volume's box.
struct Walker : detail::WalkFrame {
  const NoReturnSpace* no_return;
  Aabb fbox;
  Walker(const EvaluationContext& ctx, const sensor::CameraIntrinsics& cam, const Isometry3& T_W_C)
      : WalkFrame(ctx, cam, T_W_C), no_return(ctx.noReturnSpace()), fbox(ctx.filterGrid().bounds()) {}

  /// One ray from the camera origin along unit `dir` up to depth max_range (Algorithm 1 inner
  /// loop, or the per-pixel reference: see the Mode policies). With MarkVisitedWalkOn and
  /// `cut_t` finite, the walk ends at parameter cut_t once it is occluded: beyond it every voxel's
  /// centre is further from the camera than the ray's target, so it was sorted before the target
  /// and its visited mark can no longer change which rays are cast.
  template <typename Mode, typename Source>
  void walk(const Vec3& dir, const Source& source, Scratch& s, std::uint32_t base, ViewEvaluation& out,
            double cut_t = std::numeric_limits<double>::infinity()) const {
    ++out.rays_cast;  // counted even when the ray misses the exploration grid
    // Only the part inside the exploration grid can count; before it only occluders matter.
    double t0, t1;
    map::ray::Ray r;
    EvalCursor c;
    if (!start(dir, r, c, t0, t1)) return;
    bool seen_unknown = false, occluded = false;
    std::size_t steps = 0;
    const std::size_t spare = s.stamp.size() - Scratch::kSpareSlots;
    std::uint32_t* stamp = s.stamp.data();
    // Room for one registration per voxel the walk can enter before t1: along axis a the entries
    // are res / |dir[a]| apart.
    reserveRegistrations(s, 4 + static_cast<std::size_t>((t1 - t0) * dir.cwiseAbs().sum() / res) + 3);
    std::int64_t* reg_key = s.reg_key.data();
    std::uint8_t* reg_post = s.reg_post.data();
    const std::size_t n_start = s.n_reg;
    std::size_t n_reg = n_start;
    // With a no-return space: the registrations up to the last unknown voxel no no-return ray
    // crossed. That voxel may hold a surface the ray returns from; those before it are then seen.
    std::size_t n_keep = n_start;
    const bool predict = no_return != nullptr;
    // Until the first occupied voxel: unknown voxels in the depth range are registered unless
    // registered before (stamp base + 1); with Mode::kMarkVisited every unknown voxel is marked
    // visited (stamp >= base). Written without branches but the walk's end: which voxel is
    // unknown, visible or new follows the scene, not a pattern the branch predictor could learn.
    auto clear = [&](const EvalCursor& v) {
      ++steps;
      const std::uint8_t code = source(v);
      if (code == EvaluationContext::kWalkOccupied) {
        occluded = true;
        return false;
      }
      const bool unknown = (code & EvaluationContext::kWalkUnknown) != 0;
      const std::size_t si = unknown ? static_cast<std::size_t>(v.el) : spare + (steps & (Scratch::kSpareSlots - 1));
      const std::uint32_t st = stamp[si];
      const bool in_range = unknown & (v.depth > min_r) & (v.depth <= max_r);
      const bool fresh = in_range & (st != base + 1);
      const std::uint32_t marked = Mode::kMarkVisited ? std::max(st, base) : st;
      stamp[si] = in_range ? base + 1 : marked;
      reg_key[n_reg] = v.key;
      reg_post[n_reg] = seen_unknown;
      n_reg += fresh;
      seen_unknown |= in_range;
      if (predict) n_keep = unknown & ((code & EvaluationContext::kWalkNoReturn) == 0) ? n_reg : n_keep;
      return true;
    };
    using map::ray::Bound;
    if (clear(c)) map::ray::walk<Bound::Entry>(r, t1, c, clear);
    if (predict && !occluded && n_reg > n_keep && returnsNothing(dir, r, c, t1, source, steps)) {
      // Taken back: visited (no ray of their own), but a ray that does return may register them.
      for (std::size_t i = n_keep; i < n_reg; ++i) {
        EvalCursor k;
        k.key = reg_key[i];
        stamp[static_cast<std::size_t>(egrid_linear(k.voxel()))] = base;
      }
      out.no_return_voxels += n_reg - n_keep;
      n_reg = n_keep;
    }
    s.n_reg = n_reg;
    // Stopped at an occupied voxel (or at t1, then the walk below ends at once).
    if (Mode::kMarkVisited && occluded) {
      map::ray::walk<Bound::Entry>(r, std::min(t1, cut_t), c, [&](const EvalCursor& v) {
        ++steps;
        const std::size_t si = (source(v) & EvaluationContext::kWalkUnknown) != 0
                                   ? static_cast<std::size_t>(v.el)
                                   : spare + (steps & (Scratch::kSpareSlots - 1));
        stamp[si] = std::max(stamp[si], base);
        return true;
      });
    }
    out.ray_steps += steps;
  }

 private:
  std::int64_t egrid_linear(const VoxelIndex& v) const {
    const VoxelIndex e = v - emin;
    return e.x() + esx * e.y() + esxy * e.z();
  }

  /// The return prediction (no_return_space.hpp) for a ray that left the exploration grid at
  /// parameter t1 without meeting an occupied voxel: walks on from the cursor to the sensor's range
  /// or the filter volume's edge. True when it meets no occupied voxel and crosses the no-return
  /// space, or reaches the range inside the filter volume through known free space only.
  template <typename Source>
  bool returnsNothing(const Vec3& dir, map::ray::Ray& r, EvalCursor& c, double t1, const Source& source,
                      std::size_t& steps) const {
    const double t_range = max_r / dir.dot(zc);
    if (t1 >= t_range) return false;  // the range ends inside the exploration grid, in unknown space
    double u0 = 0, u1 = t_range;
    detail::clipToBox(o, dir, fbox, u0, u1);
    const bool reaches_range = u1 >= t_range;
    bool crossed_space = false, crossed_unknown = false, occupied = false;
    map::ray::walk<map::ray::Bound::Entry>(r, u1, c, [&](const EvalCursor& v) {
      ++steps;
      const std::uint8_t code = source(v);
      if (code == EvaluationContext::kWalkOccupied) {
        occupied = true;
        return false;
      }
      crossed_space |= (code & EvaluationContext::kWalkNoReturn) != 0;
      crossed_unknown |= (code & EvaluationContext::kWalkOutsideUnknown) != 0;
      return true;
    });
    return !occupied && (crossed_space || (reaches_range && !crossed_unknown));
  }
};

/// Moves the registrations of one evaluation into `out`.
void takeRegistrations(const Scratch& s, ViewEvaluation& out) {
  out.expected_voxels.reserve(s.n_reg);
  out.expected_posterior.assign(s.reg_post.begin(), s.reg_post.begin() + static_cast<std::ptrdiff_t>(s.n_reg));
  for (std::size_t i = 0; i < s.n_reg; ++i) {
    EvalCursor c;
    c.key = s.reg_key[i];
    out.expected_voxels.push_back(c.voxel());
    out.n_posterior += s.reg_post[i];
  }
  out.n_first = s.n_reg - out.n_posterior;
}

/// Image-plane bounds at z = 1 (pixel edges 0 and width / height).
struct FrustumBounds {
  float xmin, xmax, ymin, ymax, zmin, zmax;
  explicit FrustumBounds(const sensor::CameraIntrinsics& c)
      : xmin(static_cast<float>(-c.cx / c.fx)), xmax(static_cast<float>((c.width - c.cx) / c.fx)),
        ymin(static_cast<float>(-c.cy / c.fy)), ymax(static_cast<float>((c.height - c.cy) / c.fy)),
        zmin(static_cast<float>(c.min_range_m)), zmax(static_cast<float>(c.max_range_m)) {}
  /// Without branches (the selection loop would mispredict at every frustum edge).
  bool inside(float x, float y, float z) const {
    return (z >= zmin) & (z <= zmax) & (x >= xmin * z) & (x <= xmax * z) & (y >= ymin * z) & (y <= ymax * z);
  }
};

/// Step 1 of Algorithm 1: the unknown voxel centres inside the frustum, into s.keys, keyed for the
/// sort by (distance descending, linear index ascending): ~bits of the squared distance in the
/// high word. @return how many.
std::size_t frustumKeys(const EvaluationContext& ctx, const sensor::CameraIntrinsics& cam, const Isometry3& T_W_C,
                        Scratch& s) {
  const FrustumBounds fb(cam);
  const Isometry3 T_C_W = T_W_C.inverse();
  const Eigen::Matrix3f R = T_C_W.linear().cast<float>();
  const Eigen::Vector3f t = T_C_W.translation().cast<float>();
  const Eigen::Vector3f o = T_W_C.translation().cast<float>();
  const std::size_t n = ctx.unknownCount();
  const float* X = ctx.cx().data();
  const float* Y = ctx.cy().data();
  const float* Z = ctx.cz().data();
  const std::uint32_t* L = ctx.unknownLinear().data();
  // Every key is written, the count advances only for centres inside (no branch per voxel).
  if (s.keys.size() < n + 1) s.keys.resize(n + 1);
  std::uint64_t* keys = s.keys.data();
  std::size_t m = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const float px = R(0, 0) * X[i] + R(0, 1) * Y[i] + R(0, 2) * Z[i] + t.x();
    const float py = R(1, 0) * X[i] + R(1, 1) * Y[i] + R(1, 2) * Z[i] + t.y();
    const float pz = R(2, 0) * X[i] + R(2, 1) * Y[i] + R(2, 2) * Z[i] + t.z();
    const float dx = X[i] - o.x(), dy = Y[i] - o.y(), dzw = Z[i] - o.z();
    const float d2 = dx * dx + dy * dy + dzw * dzw;
    std::uint32_t bits;
    std::memcpy(&bits, &d2, sizeof bits);
    keys[m] = (static_cast<std::uint64_t>(~bits) << 32) | L[i];
    m += fb.inside(px, py, pz);
  }
  s.keys.resize(m);  // shrinking keeps the capacity for the next evaluation
  return m;
}

template <typename Source>
ViewEvaluation voxelSorting(const EvaluationContext& ctx, const sensor::CameraIntrinsics& cam,
                            const Isometry3& T_W_C, const Source& source, bool record_targets) {
  ViewEvaluation out;
  ScratchLease lease(ctx);
  Scratch& s = *lease;
  const std::uint32_t base = s.begin(ctx.explorationGrid().count());
  out.frustum_voxels = frustumKeys(ctx, cam, T_W_C, s);
  // Step 2: furthest first.
  radixSort(s.keys, s.tmp);

  // Step 3: one ray per voxel not yet visited.
  const Walker w(ctx, cam, T_W_C);
  const map::VoxelGrid& eg = ctx.explorationGrid();
  // Once a ray is occluded it only marks voxels visited, which matters only for voxels sorted
  // after its target, i.e. not further away. A voxel entered at ray parameter t has its centre at
  // distance >= t - half_diagonal, so past target distance + half_diagonal (+ a margin far above
  // the float rounding of the sort keys) nothing the ray could mark is still to come.
  const double half_diagonal = 0.5 * std::sqrt(3.0) * eg.resolution_m;
  for (std::uint64_t k : s.keys) {
    const std::uint32_t lin = static_cast<std::uint32_t>(k & 0xffffffffu);
    if (s.stamp[lin] >= base) continue;
    const VoxelIndex target = eg.fromLinear(lin);
    const Vec3 dir = (eg.center(target) - w.o).normalized();
    const std::uint32_t d2_bits = ~static_cast<std::uint32_t>(k >> 32);
    float d2;
    std::memcpy(&d2, &d2_bits, sizeof d2);
    const double d = std::sqrt(static_cast<double>(d2));
    const std::size_t n_before = s.n_reg;
    w.walk<MarkVisitedWalkOn>(dir, source, s, base, out, d + half_diagonal + 1e-4 + 1e-5 * d);
    if (record_targets) out.registered_by_target.insert(out.registered_by_target.end(), s.n_reg - n_before, target);
    if (s.stamp[lin] < base) s.stamp[lin] = base;  // rounding guard: never revisit a target
  }
  takeRegistrations(s, out);
  return out;
}

}  // namespace

VoxelSortingEvaluator::VoxelSortingEvaluator(const sensor::CameraIntrinsics& camera) : camera_(camera) {
  camera_.validate("evaluation camera");
}

ViewEvaluation VoxelSortingEvaluator::evaluate(const EvaluationContext& ctx, const Isometry3& T_W_C) const {
  if (!ctx.walkCodes().empty() && !force_state_queries_)
    return voxelSorting(ctx, camera_, T_W_C, walkCodes(ctx), record_targets_);
  return voxelSorting(ctx, camera_, T_W_C, stateQueries(ctx), record_targets_);
}

PerPixelEvaluator::PerPixelEvaluator(const sensor::CameraIntrinsics& camera, int pixel_stride)
    : camera_(camera), pixel_stride_(pixel_stride) {
  camera_.validate("evaluation camera");
  if (pixel_stride < 1)
    throw InputError("", "evaluation.pixel_stride", "must be >= 1, got " + std::to_string(pixel_stride));
  rays_C_ = camera_.pixelRays(pixel_stride_);
}

ViewEvaluation PerPixelEvaluator::evaluate(const EvaluationContext& ctx, const Isometry3& T_W_C) const {
  ViewEvaluation out;
  ScratchLease lease(ctx);
  Scratch& s = *lease;
  const std::uint32_t base = s.begin(ctx.explorationGrid().count());
  const Walker w(ctx, camera_, T_W_C);
  const Mat3 R = T_W_C.linear();
  out.frustum_voxels = 0;
  auto run = [&](const auto& source) {
    for (const Vec3& r : rays_C_) w.walk<StopAtOccupied>((R * r).normalized(), source, s, base, out);
  };
  if (!ctx.walkCodes().empty())
    run(walkCodes(ctx));
  else
    run(stateQueries(ctx));
  takeRegistrations(s, out);
  return out;
}

std::vector<ViewEvaluation> evaluateAll(const ViewEvaluator& evaluator, const EvaluationContext& ctx,
                                        const std::vector<Isometry3>& poses, unsigned threads) {
  std::vector<ViewEvaluation> out(poses.size());
  parallelFor(poses.size(), threads, [&](std::size_t i) { out[i] = evaluator.evaluate(ctx, poses[i]); });
  return out;
}

std::size_t frustumTouchBound(const map::VoxelGrid& g, const sensor::CameraIntrinsics& cam,
                              const Isometry3& T_W_C) {
  const FrustumBounds fb(cam);
  const Isometry3 T_C_W = T_W_C.inverse();
  const Eigen::Matrix3f R = T_C_W.linear().cast<float>();
  const Eigen::Vector3f t = T_C_W.translation().cast<float>();
  const float res = static_cast<float>(g.resolution_m);
  std::size_t inside = 0;
  for (int k = 0; k < g.dims.z(); ++k) {
    const float z = (static_cast<float>(g.min_index.z() + k) + 0.5f) * res;
    for (int j = 0; j < g.dims.y(); ++j) {
      const float y = (static_cast<float>(g.min_index.y() + j) + 0.5f) * res;
      const Eigen::Vector3f row = R.col(1) * y + R.col(2) * z + t;
      for (int i = 0; i < g.dims.x(); ++i) {
        const float x = (static_cast<float>(g.min_index.x() + i) + 0.5f) * res;
        const float px = R(0, 0) * x + row.x(), py = R(1, 0) * x + row.y(), pz = R(2, 0) * x + row.z();
        inside += fb.inside(px, py, pz) ? 1u : 0u;
      }
    }
  }
  return inside;
}

bool occludedOnSegment(const map::OccupancyMap& map, const Vec3& origin_W, const VoxelIndex& target) {
  const map::VoxelGrid& f = map.filterGrid();
  bool occluded = false;
  walkSegment(origin_W, f.center(target), f.resolution_m, [&](const VoxelIndex& idx) {
    if (idx == target) return false;
    if (map.state(idx) == VoxelState::Occupied) {
      occluded = true;
      return false;
    }
    return true;
  });
  return occluded;
}

const Registry<EvaluatorEntry>& evaluators() {
  static const Registry<EvaluatorEntry> registry = [] {
    std::vector<EvaluatorEntry> entries = {
        {VoxelSortingEvaluator::kType, "Algorithm 1: voxel-sorting ray casting (paper 3.5)", false,
         [](const EvaluationConfig&, const sensor::CameraIntrinsics& camera) -> std::unique_ptr<ViewEvaluator> {
           return std::make_unique<VoxelSortingEvaluator>(camera);
         }},
        {PerPixelEvaluator::kType, "one ray per pixel counting unknown voxels, the reference Algorithm 1 replaces", false,
         [](const EvaluationConfig& c, const sensor::CameraIntrinsics& camera) -> std::unique_ptr<ViewEvaluator> {
           return std::make_unique<PerPixelEvaluator>(camera, c.pixel_stride);
         }},
    };
    for (EvaluatorEntry& m : metricEvaluators()) entries.push_back(std::move(m));
    return Registry<EvaluatorEntry>("evaluation.type", "evaluator", std::move(entries));
  }();
  return registry;
}

std::unique_ptr<ViewEvaluator> makeEvaluator(const EvaluationConfig& config, const sensor::CameraIntrinsics& camera) {
  return evaluators().get(config.type).make(config, camera);
}

}  // namespace nbv::evaluation

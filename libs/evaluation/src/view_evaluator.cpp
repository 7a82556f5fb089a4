#include "nbv/evaluation/view_evaluator.hpp"

#include <algorithm>
#include <array>
#include <cstring>
#include <limits>

#include "nbv/core/error.hpp"
#include "nbv/core/parallel.hpp"

namespace nbv::evaluation {

using map::VoxelIndex;
using map::VoxelState;

ViewEvaluator::~ViewEvaluator() = default;

EvaluationContext::EvaluationContext(const map::OccupancyMap& map)
    : map_(&map), dense_(map.denseFilterStates()) {
  const map::VoxelGrid& g = map.explorationGrid();
  if (g.count() >= 0xffffffffULL)
    throw InputError("evaluation: exploration grid of " + std::to_string(g.count()) +
                     " voxels exceeds the 32-bit index this evaluator uses");
  const std::vector<VoxelState>& states = map.explorationStates();
  std::size_t n = 0;
  for (VoxelState s : states) n += (s == VoxelState::Unknown);
  unknown_linear_.reserve(n);
  cx_.reserve(n);
  cy_.reserve(n);
  cz_.reserve(n);
  for (std::size_t i = 0; i < states.size(); ++i) {
    if (states[i] != VoxelState::Unknown) continue;
    const Vec3 c = g.center(g.fromLinear(i));
    unknown_linear_.push_back(static_cast<std::uint32_t>(i));
    cx_.push_back(static_cast<float>(c.x()));
    cy_.push_back(static_cast<float>(c.y()));
    cz_.push_back(static_cast<float>(c.z()));
  }
  // Occupied voxels of the filter volume outside the exploration grid (they occlude, paper 3.5).
  const map::VoxelGrid& f = map.filterGrid();
  VoxelIndex lo = VoxelIndex::Constant(std::numeric_limits<int>::max());
  VoxelIndex hi = VoxelIndex::Constant(std::numeric_limits<int>::min());
  bool any = false;
  for (int z = 0; z < f.dims.z(); ++z)
    for (int y = 0; y < f.dims.y(); ++y) {
      const std::size_t row = static_cast<std::size_t>(f.dims.x()) *
                              (static_cast<std::size_t>(y) + static_cast<std::size_t>(f.dims.y()) * static_cast<std::size_t>(z));
      for (int x = 0; x < f.dims.x(); ++x) {
        const VoxelIndex idx = f.min_index + VoxelIndex(x, y, z);
        const VoxelState st = dense_ ? dense_[row + static_cast<std::size_t>(x)] : map.state(idx);
        if (st != VoxelState::Occupied || g.contains(idx)) continue;
        lo = lo.cwiseMin(idx);
        hi = hi.cwiseMax(idx);
        any = true;
      }
    }
  if (any) outside_occluders_ = Aabb{lo.cast<double>() * f.resolution_m, (hi + VoxelIndex::Ones()).cast<double>() * f.resolution_m};
}

namespace {

/// Thread-local per-evaluation scratch. stamp[e] (exploration-grid linear index) is
/// >= 2 * epoch when voxel e was visited in the current evaluation and == 2 * epoch + 1 when it
/// was also registered as expected-to-be-known; a new evaluation only increments the epoch, so
/// each candidate costs O(frustum voxels + ray steps), not O(grid).
struct Scratch {
  std::vector<std::uint32_t> stamp;
  std::uint32_t epoch = 0;
  std::vector<std::uint64_t> keys, tmp;

  std::uint32_t begin(std::size_t n) {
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

Scratch& threadScratch() {
  thread_local Scratch s;
  return s;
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

/// Geometry shared by the walks of one evaluation.
struct Walker {
  double res;
  VoxelIndex fmin, emin;
  unsigned fdx, fdy, fdz, edx, edy, edz;
  Aabb fbox, ebox;
  std::optional<Aabb> occ_box;
  Vec3 o, zc;
  double min_r, max_r;

  Walker(const EvaluationContext& ctx, const sensor::CameraIntrinsics& cam, const Isometry3& T_W_C) {
    const map::VoxelGrid& f = ctx.filterGrid();
    const map::VoxelGrid& e = ctx.explorationGrid();
    res = f.resolution_m;
    fmin = f.min_index;
    emin = e.min_index;
    fdx = static_cast<unsigned>(f.dims.x());
    fdy = static_cast<unsigned>(f.dims.y());
    fdz = static_cast<unsigned>(f.dims.z());
    edx = static_cast<unsigned>(e.dims.x());
    edy = static_cast<unsigned>(e.dims.y());
    edz = static_cast<unsigned>(e.dims.z());
    fbox = f.bounds();
    ebox = e.bounds();
    occ_box = ctx.outsideOccluderBox();
    o = T_W_C.translation();
    zc = T_W_C.linear().col(2);
    min_r = cam.min_range_m;
    max_r = cam.max_range_m;
  }

  /// One ray from the camera origin along unit `dir` up to depth max_range (Algorithm 1 inner
  /// loop). mark_visited: Algorithm 1 marks every unknown voxel passed; stop_at_occupied: the
  /// per-pixel reference stops, Algorithm 1 walks on marking the occluded voxels.
  template <typename StateAt>
  void walk(const Vec3& dir, const StateAt& state_at, std::vector<std::uint32_t>& stamp,
            std::uint32_t base, bool mark_visited, bool stop_at_occupied, ViewEvaluation& out,
            const VoxelIndex* record_target = nullptr) const {
    ++out.rays_cast;  // counted even when the ray misses the exploration grid
    const double dz = dir.dot(zc);
    if (dz <= 0) return;
    // Only the part inside the exploration grid can count; before it only occluders matter.
    double t0 = 0, t1 = max_r / dz;
    detail::clipToBox(o, dir, ebox, t0, t1);
    if (t0 > t1) return;
    if (occ_box && t0 > 0) {
      double u0 = 0, u1 = t1;
      detail::clipToBox(o, dir, *occ_box, u0, u1);
      if (u0 <= u1) t0 = std::min(t0, u0);
    }
    detail::Dda dda(o, dir, t0, t1, res);
    bool occluded = false, seen_unknown = false;
    std::size_t steps = 0;
    // Coordinates relative to both grids, linear indices and the centre's depth are carried along
    // incrementally: one voxel step changes one axis by +-1.
    VoxelIndex f = dda.idx - fmin, e = dda.idx - emin;
    const std::ptrdiff_t fstride[3] = {1, static_cast<std::ptrdiff_t>(fdx),
                                       static_cast<std::ptrdiff_t>(fdx) * static_cast<std::ptrdiff_t>(fdy)};
    const std::ptrdiff_t estride[3] = {1, static_cast<std::ptrdiff_t>(edx),
                                       static_cast<std::ptrdiff_t>(edx) * static_cast<std::ptrdiff_t>(edy)};
    std::ptrdiff_t fl = f.x() + fstride[1] * f.y() + fstride[2] * f.z();
    std::ptrdiff_t el = e.x() + estride[1] * e.y() + estride[2] * e.z();
    double depth = ((dda.idx.cast<double>().array() + 0.5).matrix() * res - o).dot(zc);
    double ddepth[3];
    for (int a = 0; a < 3; ++a) ddepth[a] = res * dda.step[a] * zc[a];
    for (;;) {
      ++steps;
      const bool in_filter = static_cast<unsigned>(f.x()) < fdx && static_cast<unsigned>(f.y()) < fdy &&
                             static_cast<unsigned>(f.z()) < fdz;
      // Outside the filter volume a voxel is unknown, neither counted nor occluding.
      if (in_filter) {
        const VoxelState st = state_at(dda.idx, static_cast<std::size_t>(fl));
        if (st == VoxelState::Occupied) {
          if (stop_at_occupied) break;
          occluded = true;
        } else if (st == VoxelState::Unknown && static_cast<unsigned>(e.x()) < edx &&
                   static_cast<unsigned>(e.y()) < edy && static_cast<unsigned>(e.z()) < edz) {
          // (unknown outside the exploration volume: ignored)
          std::uint32_t& s = stamp[static_cast<std::size_t>(el)];
          if (mark_visited && s < base) s = base;
          if (!occluded && depth > min_r && depth <= max_r) {
            if (s != base + 1) {
              s = base + 1;
              if (seen_unknown)
                ++out.n_posterior;
              else
                ++out.n_first;
              out.expected_voxels.push_back(dda.idx);
              out.expected_posterior.push_back(seen_unknown ? 1 : 0);
              if (record_target) out.registered_by_target.push_back(*record_target);
            }
            seen_unknown = true;
          }
        }
      }
      const int a = dda.t_max.x() < dda.t_max.y() ? (dda.t_max.x() < dda.t_max.z() ? 0 : 2)
                                                  : (dda.t_max.y() < dda.t_max.z() ? 1 : 2);
      if (dda.t_max[a] > dda.t_end) break;
      const int st = dda.step[a];
      dda.idx[a] += st;
      dda.t_max[a] += dda.t_delta[a];
      f[a] += st;
      e[a] += st;
      fl += st * fstride[a];
      el += st * estride[a];
      depth += ddepth[a];
    }
    out.ray_steps += steps;
  }
};

/// Image-plane bounds at z = 1 (pixel edges 0 and width / height).
struct FrustumBounds {
  float xmin, xmax, ymin, ymax, zmin, zmax;
  explicit FrustumBounds(const sensor::CameraIntrinsics& c)
      : xmin(static_cast<float>(-c.cx / c.fx)), xmax(static_cast<float>((c.width - c.cx) / c.fx)),
        ymin(static_cast<float>(-c.cy / c.fy)), ymax(static_cast<float>((c.height - c.cy) / c.fy)),
        zmin(static_cast<float>(c.min_range_m)), zmax(static_cast<float>(c.max_range_m)) {}
  bool inside(float x, float y, float z) const {
    return z >= zmin && z <= zmax && x >= xmin * z && x <= xmax * z && y >= ymin * z && y <= ymax * z;
  }
};

template <typename StateAt>
ViewEvaluation voxelSorting(const EvaluationContext& ctx, const sensor::CameraIntrinsics& cam,
                            const Isometry3& T_W_C, const StateAt& state_at, bool record_targets) {
  ViewEvaluation out;
  Scratch& s = threadScratch();
  const std::uint32_t base = s.begin(ctx.explorationGrid().count());
  const FrustumBounds fb(cam);
  const Isometry3 T_C_W = T_W_C.inverse();
  const Eigen::Matrix3f R = T_C_W.linear().cast<float>();
  const Eigen::Vector3f t = T_C_W.translation().cast<float>();
  const Eigen::Vector3f o = T_W_C.translation().cast<float>();

  // Step 1 of Algorithm 1: unknown voxel centres inside the frustum, keyed for the sort by
  // (distance descending, linear index ascending): ~bits of the squared distance in the high word.
  const std::size_t n = ctx.unknownCount();
  const float* X = ctx.cx().data();
  const float* Y = ctx.cy().data();
  const float* Z = ctx.cz().data();
  const std::uint32_t* L = ctx.unknownLinear().data();
  s.keys.clear();
  for (std::size_t i = 0; i < n; ++i) {
    const float px = R(0, 0) * X[i] + R(0, 1) * Y[i] + R(0, 2) * Z[i] + t.x();
    const float py = R(1, 0) * X[i] + R(1, 1) * Y[i] + R(1, 2) * Z[i] + t.y();
    const float pz = R(2, 0) * X[i] + R(2, 1) * Y[i] + R(2, 2) * Z[i] + t.z();
    if (!fb.inside(px, py, pz)) continue;
    const float dx = X[i] - o.x(), dy = Y[i] - o.y(), dzw = Z[i] - o.z();
    const float d2 = dx * dx + dy * dy + dzw * dzw;
    std::uint32_t bits;
    std::memcpy(&bits, &d2, sizeof bits);
    s.keys.push_back((static_cast<std::uint64_t>(~bits) << 32) | L[i]);
  }
  out.frustum_voxels = s.keys.size();
  // Step 2: furthest first.
  radixSort(s.keys, s.tmp);

  // Step 3: one ray per voxel not yet visited.
  const Walker w(ctx, cam, T_W_C);
  const map::VoxelGrid& eg = ctx.explorationGrid();
  for (std::uint64_t k : s.keys) {
    const std::uint32_t lin = static_cast<std::uint32_t>(k & 0xffffffffu);
    if (s.stamp[lin] >= base) continue;
    const VoxelIndex target = eg.fromLinear(lin);
    const Vec3 dir = (eg.center(target) - w.o).normalized();
    w.walk(dir, state_at, s.stamp, base, /*mark_visited=*/true, /*stop_at_occupied=*/false, out,
           record_targets ? &target : nullptr);
    if (s.stamp[lin] < base) s.stamp[lin] = base;  // rounding guard: never revisit a target
  }
  return out;
}

}  // namespace

VoxelSortingEvaluator::VoxelSortingEvaluator(const sensor::CameraIntrinsics& camera) : camera_(camera) {
  camera_.validate("evaluation camera");
}

ViewEvaluation VoxelSortingEvaluator::evaluate(const EvaluationContext& ctx, const Isometry3& T_W_C) const {
  const map::VoxelState* dense = ctx.denseStates();
  if (dense && !force_state_queries_)
    return voxelSorting(ctx, camera_, T_W_C, [dense](const VoxelIndex&, std::size_t fl) { return dense[fl]; }, record_targets_);
  const map::OccupancyMap& m = ctx.map();
  return voxelSorting(ctx, camera_, T_W_C, [&m](const VoxelIndex& idx, std::size_t) { return m.state(idx); },
                      record_targets_);
}

PerPixelEvaluator::PerPixelEvaluator(const sensor::CameraIntrinsics& camera, int pixel_stride)
    : camera_(camera), pixel_stride_(pixel_stride) {
  camera_.validate("evaluation camera");
  if (pixel_stride < 1)
    throw InputError("", "evaluation.pixel_stride", "must be >= 1, got " + std::to_string(pixel_stride));
  for (int v = 0; v < camera_.height; v += pixel_stride_)
    for (int u = 0; u < camera_.width; u += pixel_stride_) rays_C_.push_back(camera_.pixelRay(u + 0.5, v + 0.5));
}

ViewEvaluation PerPixelEvaluator::evaluate(const EvaluationContext& ctx, const Isometry3& T_W_C) const {
  ViewEvaluation out;
  Scratch& s = threadScratch();
  const std::uint32_t base = s.begin(ctx.explorationGrid().count());
  const Walker w(ctx, camera_, T_W_C);
  const Mat3 R = T_W_C.linear();
  out.frustum_voxels = 0;
  auto run = [&](const auto& state_at) {
    for (const Vec3& r : rays_C_)
      w.walk((R * r).normalized(), state_at, s.stamp, base, /*mark_visited=*/false, /*stop_at_occupied=*/true, out);
  };
  if (const map::VoxelState* dense = ctx.denseStates()) {
    run([dense](const VoxelIndex&, std::size_t fl) { return dense[fl]; });
  } else {
    const map::OccupancyMap& m = ctx.map();
    run([&m](const VoxelIndex& idx, std::size_t) { return m.state(idx); });
  }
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

std::unique_ptr<ViewEvaluator> makeEvaluator(const EvaluationConfig& config, const sensor::CameraIntrinsics& camera) {
  if (config.type == "voxel_sorting") return std::make_unique<VoxelSortingEvaluator>(camera);
  if (config.type == "per_pixel") return std::make_unique<PerPixelEvaluator>(camera, config.pixel_stride);
  throw InputError("", "evaluation.type", "unknown evaluator '" + config.type + "' (voxel_sorting, per_pixel)");
}

}  // namespace nbv::evaluation

#pragma once
// The set-up every evaluation walk of one view shares: the voxel-sorting and per-pixel walks
// (view_evaluator.cpp) and the metrics' (metrics.cpp) start their rays here, so the segment a ray
// walks, its first voxel and the cursor's strides are decided in one place.

#include <cstdint>
#include <optional>

#include "nbv/evaluation/view_evaluator.hpp"
#include "nbv/map/ray_walker.hpp"

namespace nbv::evaluation::detail {

/// One view's walk geometry: the walk and exploration grids' strides, the exploration box and the
/// box of the occupied voxels outside it, the camera origin and optical axis, the depth range.
struct WalkFrame {
  double res;
  Aabb ebox;
  std::optional<Aabb> occ_box;
  Vec3 o, zc;
  double min_r, max_r;
  std::int64_t wsx, wsxy, esx, esxy;
  map::VoxelIndex wmin, emin;

  WalkFrame(const EvaluationContext& ctx, const sensor::CameraIntrinsics& cam, const Isometry3& T_W_C) {
    const map::VoxelGrid& w = ctx.walkGrid();
    const map::VoxelGrid& e = ctx.explorationGrid();
    res = e.resolution_m;
    wmin = w.min_index;
    emin = e.min_index;
    wsx = w.dims.x();
    wsxy = wsx * w.dims.y();
    esx = e.dims.x();
    esxy = esx * e.dims.y();
    ebox = e.bounds();
    occ_box = ctx.outsideOccluderBox();
    o = T_W_C.translation();
    zc = T_W_C.linear().col(2);
    min_r = cam.min_range_m;
    max_r = cam.max_range_m;
  }

  /// Starts the ray from the camera origin along unit `dir` up to depth max_range: the segment
  /// [t0, t1] it walks (evaluationSegment), its DDA state and the cursor at its first voxel (walk-
  /// and exploration-grid linear indices, centre depth, and the 3D key when Cursor::kHasKey), with
  /// the cursor's step per DDA selector. @return false when the ray points away from the view or
  /// misses both boxes (nothing to walk).
  template <typename Cursor>
  bool start(const Vec3& dir, map::ray::Ray& r, Cursor& c, double& t0, double& t1) const {
    const double dz = dir.dot(zc);
    if (dz <= 0) return false;
    if (!evaluationSegment(o, dir, max_r / dz, ebox, occ_box, t0, t1)) return false;
    map::VoxelIndex first;
    r = map::ray::startAt(o, dir, t0, res, first);
    const map::VoxelIndex wr = first - wmin, er = first - emin;
    c.wl = wr.x() + wsx * wr.y() + wsxy * wr.z();
    c.el = er.x() + esx * er.y() + esxy * er.z();
    c.depth = ((first.cast<double>().array() + 0.5).matrix() * res - o).dot(zc);
    const std::int64_t ws[3] = {1, wsx, wsxy}, es[3] = {1, esx, esxy};
    for (int sel = 0; sel < 4; ++sel) {
      const int a = map::ray::kAxisOfSelector[sel], st = r.step[a];
      c.dwl[sel] = st * ws[a];
      c.del[sel] = st * es[a];
      c.ddepth[sel] = res * st * zc[a];
    }
    if constexpr (Cursor::kHasKey) {
      c.key = (first.x() + Cursor::kKeyBias) + ((first.y() + Cursor::kKeyBias) << 21) +
              (std::int64_t(first.z() + Cursor::kKeyBias) << 42);
      const std::int64_t ks[3] = {1, std::int64_t(1) << 21, std::int64_t(1) << 42};
      for (int sel = 0; sel < 4; ++sel) c.dkey[sel] = r.step[map::ray::kAxisOfSelector[sel]] * ks[map::ray::kAxisOfSelector[sel]];
    }
    return true;
  }
};

}  // namespace nbv::evaluation::detail

#pragma once
// 3D DDA (Amanatides & Woo 1987) on the world-aligned grid of voxel_grid.hpp: voxel k covers
// [k res, (k + 1) res). Header-only so the evaluators' inner loops inline it.

#include <cmath>
#include <limits>

#include "nbv/core/types.hpp"
#include "nbv/map/voxel_grid.hpp"

namespace nbv::evaluation::detail {

/// Walks the voxels a ray origin + t dir (dir a unit vector) passes for t in [t_start, t_end].
struct Dda {
  map::VoxelIndex idx;
  Eigen::Vector3i step;
  Vec3 t_max, t_delta;
  double t_end;

  Dda(const Vec3& origin, const Vec3& dir, double t_start, double t_end_, double res) : t_end(t_end_) {
    const Vec3 p = origin + t_start * dir;
    constexpr double inf = std::numeric_limits<double>::infinity();
    const double inv = 1.0 / res;  // same rounding as VoxelGrid::indexOf (OctoMap's coordToKey)
    for (int a = 0; a < 3; ++a) {
      idx[a] = static_cast<int>(std::floor(inv * p[a]));
      if (dir[a] > 0) {
        step[a] = 1;
        t_delta[a] = res / dir[a];
        t_max[a] = t_start + ((idx[a] + 1) * res - p[a]) / dir[a];
      } else if (dir[a] < 0) {
        step[a] = -1;
        t_delta[a] = -res / dir[a];
        t_max[a] = t_start + (idx[a] * res - p[a]) / dir[a];
      } else {
        step[a] = 0;
        t_delta[a] = inf;
        t_max[a] = inf;
      }
    }
  }

  /// Moves to the next voxel; false when its entry point lies beyond t_end.
  bool next() {
    int a = t_max.x() < t_max.y() ? (t_max.x() < t_max.z() ? 0 : 2) : (t_max.y() < t_max.z() ? 1 : 2);
    if (t_max[a] > t_end) return false;
    idx[a] += step[a];
    t_max[a] += t_delta[a];
    return true;
  }
};

/// [t0, t1] of the ray inside the box, or t0 > t1 when it misses (slab test).
inline void clipToBox(const Vec3& o, const Vec3& dir, const Aabb& box, double& t0, double& t1) {
  for (int a = 0; a < 3; ++a) {
    if (dir[a] == 0.0) {
      if (o[a] < box.min[a] || o[a] > box.max[a]) {
        t0 = 1.0;
        t1 = 0.0;
        return;
      }
      continue;
    }
    double ta = (box.min[a] - o[a]) / dir[a], tb = (box.max[a] - o[a]) / dir[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
}

}  // namespace nbv::evaluation::detail

namespace nbv::evaluation {

template <typename Visit>
std::size_t walkSegment(const Vec3& a, const Vec3& b, double resolution, Visit&& visit) {
  const Vec3 d = b - a;
  const double len = d.norm();
  const double inv = 1.0 / resolution;
  const map::VoxelIndex last(static_cast<int>(std::floor(inv * b.x())), static_cast<int>(std::floor(inv * b.y())),
                             static_cast<int>(std::floor(inv * b.z())));
  if (len <= 0.0) {
    visit(last);
    return 1;
  }
  detail::Dda dda(a, d / len, 0.0, len + resolution, resolution);
  std::size_t n = 0;
  for (;;) {
    ++n;
    if (!visit(static_cast<const map::VoxelIndex&>(dda.idx))) return n;
    if (dda.idx == last) return n;
    if (!dda.next()) return n;
  }
}

}  // namespace nbv::evaluation

#pragma once
// A tiny analytic depth "renderer" for map tests: pinhole rays against axis-aligned boxes, so the
// map tests do not depend on the scene/sensor_sim modules.
#include <cmath>
#include <limits>
#include <vector>

#include "nbv/core/look_at.hpp"
#include "nbv/core/point_cloud.hpp"
#include "nbv/core/rng.hpp"

namespace nbv::map::test {

using nbv::lookAt;  // nbv/core/look_at.hpp

/// Distance along unit `d` from `o` to box `b`, or +inf (slab method).
inline double rayBox(const Vec3& o, const Vec3& d, const Aabb& b) {
  double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    const double inv = 1.0 / d[a];
    double ta = (b.min[a] - o[a]) * inv, tb = (b.max[a] - o[a]) * inv;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return std::numeric_limits<double>::infinity();
  }
  return t0 > 1e-9 ? t0 : std::numeric_limits<double>::infinity();
}

/// Renders width x height rays (58 x 45 degree FOV) from T_W_C against `boxes`; hits within
/// [0.1, max_range] m become points. With rng, Gaussian depth noise of sigma_m is added.
inline PointCloud renderBoxes(const Isometry3& T_W_C, const std::vector<Aabb>& boxes, int width = 160,
                              int height = 120, double max_range = 3.5, Rng* rng = nullptr,
                              double sigma_m = 0.002) {
  PointCloud pc;
  pc.origin_W = T_W_C.translation();
  const double fx = 0.5 * width / std::tan(0.5 * 58.0 * M_PI / 180.0);
  const double fy = 0.5 * height / std::tan(0.5 * 45.0 * M_PI / 180.0);
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) {
      const Vec3 d_C((u + 0.5 - 0.5 * width) / fx, (v + 0.5 - 0.5 * height) / fy, 1.0);
      const Vec3 d = (T_W_C.linear() * d_C).normalized();
      double t = std::numeric_limits<double>::infinity();
      for (const Aabb& b : boxes) t = std::min(t, rayBox(pc.origin_W, d, b));
      if (!(t >= 0.1 && t <= max_range)) continue;
      if (rng) t += rng->normal(0.0, sigma_m);
      pc.points_W.push_back((pc.origin_W + t * d).cast<float>());
    }
  return pc;
}

}  // namespace nbv::map::test

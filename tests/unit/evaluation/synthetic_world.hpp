#pragma once
// Small deterministic worlds for the evaluation, scoring and views tests: axis-aligned boxes seen
// by an analytic pinhole "renderer", integrated into a real occupancy map.
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "nbv/core/point_cloud.hpp"
#include "nbv/core/rng.hpp"
#include "nbv/map/occupancy_map.hpp"

namespace nbv::evaltest {

/// Optical frame (z forward, x right, y down) at `eye` looking at `target`, world z up.
inline Isometry3 lookAt(const Vec3& eye, const Vec3& target) {
  const Vec3 z = (target - eye).normalized();
  Vec3 up(0, 0, 1);
  if (std::abs(z.dot(up)) > 0.99) up = Vec3(0, 1, 0);
  const Vec3 x = z.cross(up).normalized();
  const Vec3 y = z.cross(x);
  Isometry3 T = Isometry3::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = eye;
  return T;
}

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

/// A width x height cloud (58 x 45 degree FOV) of the boxes seen from T_W_C, hits within
/// [0.1, max_range] m.
inline PointCloud renderBoxes(const Isometry3& T_W_C, const std::vector<Aabb>& boxes, int width = 160,
                              int height = 120, double max_range = 3.5) {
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
      pc.points_W.push_back((pc.origin_W + t * d).cast<float>());
    }
  return pc;
}

/// Exploration volume [0,1] x [-0.5,0.5] x [0,1]; filter volume twice the side.
inline Aabb testVolume() { return Aabb{Vec3(0, -0.5, 0), Vec3(1, 0.5, 1)}; }

inline std::unique_ptr<map::OccupancyMap> emptyMap(double res = 0.05, const std::string& backend = "fast") {
  map::MapConfig c;
  c.resolution_m = res;
  c.backend = backend;
  return map::makeOccupancyMap(c, testVolume());
}

/// Random boxes inside the exploration volume plus a back wall, for occlusion.
inline std::vector<Aabb> randomBoxes(Rng& rng, int n) {
  std::vector<Aabb> boxes;
  for (int i = 0; i < n; ++i) {
    const Vec3 c(rng.uniform(0.1, 0.9), rng.uniform(-0.4, 0.4), rng.uniform(0.1, 0.9));
    const Vec3 h(rng.uniform(0.03, 0.15), rng.uniform(0.03, 0.2), rng.uniform(0.03, 0.2));
    boxes.push_back(Aabb{c - h, c + h});
  }
  boxes.push_back(Aabb{Vec3(1.2, -1.0, -0.5), Vec3(1.3, 1.0, 1.5)});  // wall behind the volume
  return boxes;
}

/// A camera in front of the volume (x < 0, inside the filter volume) looking at a point in it.
inline Isometry3 randomFrontPose(Rng& rng) {
  const Vec3 eye(rng.uniform(-0.45, -0.15), rng.uniform(-0.8, 0.8), rng.uniform(0.0, 1.4));
  const Vec3 target(rng.uniform(0.2, 0.8), rng.uniform(-0.3, 0.3), rng.uniform(0.2, 0.8));
  return lookAt(eye, target);
}

/// A map with `boxes` partly observed from `scans` random front poses.
inline std::unique_ptr<map::OccupancyMap> randomMap(Rng& rng, int n_boxes, int scans, double res = 0.05,
                                                    const std::string& backend = "fast") {
  auto m = emptyMap(res, backend);
  const std::vector<Aabb> boxes = randomBoxes(rng, n_boxes);
  for (int s = 0; s < scans; ++s) m->integrate(renderBoxes(randomFrontPose(rng), boxes));
  return m;
}

}  // namespace nbv::evaltest

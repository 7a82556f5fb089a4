#include "nbv/sensor_sim/depth_renderer.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "nbv/core/parallel.hpp"

namespace nbv::sensor_sim {

void DepthNoise::validate(const std::string& where) const { config::validate(*this, where); }

DepthNoise loadDepthNoise(const YamlReader& r) { return config::load<DepthNoise>(r); }

std::size_t DepthImage::validCount() const {
  return static_cast<std::size_t>(std::count_if(depth_m.begin(), depth_m.end(), [](float d) { return d > 0; }));
}

DepthRenderer::DepthRenderer(const scene::RayCaster& caster, sensor::CameraIntrinsics intrinsics,
                             DepthNoise noise, unsigned threads, bool report_no_return)
    : caster_(caster), intr_(std::move(intrinsics)), noise_(noise), threads_(threads),
      report_no_return_(report_no_return) {
  intr_.validate("camera");
  noise_.validate("noise");
  const std::size_t n = static_cast<std::size_t>(intr_.width) * intr_.height;
  unit_rays_C_.resize(n);
  ray_z_.resize(n);
  float min_z = 1.0f;
  const std::vector<Vec3> rays = intr_.pixelRays();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 d = rays[i].normalized();
    unit_rays_C_[i] = d.cast<float>();
    ray_z_[i] = static_cast<float>(d.z());
    min_z = std::min(min_z, ray_z_[i]);
  }
  // Slightly past the far limit so a surface exactly at max range is still found.
  t_max_ = static_cast<float>(intr_.max_range_m * 1.001) / min_z;
}

Frame DepthRenderer::render(const Isometry3& T_W_C, Rng& rng, const FrameGeometry* geometry) const {
  Frame f;
  f.T_W_C = T_W_C;
  f.depth.width = intr_.width;
  f.depth.height = intr_.height;
  f.depth.depth_m.assign(static_cast<std::size_t>(intr_.width) * intr_.height, 0.0f);
  f.cloud.origin_W = T_W_C.translation();

  // One draw from the caller's generator per frame, so consecutive frames get fresh noise; rows
  // then fork from it by row index, which keeps the result independent of the thread count.
  const Rng frame_rng(rng.engine()());
  const Eigen::Matrix3f R = T_W_C.rotation().cast<float>();
  const Vec3f o = T_W_C.translation().cast<float>();
  const float min_r = static_cast<float>(intr_.min_range_m), max_r = static_cast<float>(intr_.max_range_m);
  const int W = intr_.width;
  std::vector<std::vector<Vec3f>> row_points(static_cast<std::size_t>(intr_.height));
  std::vector<std::vector<Vec3f>> row_no_return(report_no_return_ ? static_cast<std::size_t>(intr_.height) : 0);
  std::vector<std::size_t> row_geometry(geometry ? static_cast<std::size_t>(intr_.height) : 0, 0);

  parallelFor(static_cast<std::size_t>(intr_.height), threads_, [&](std::size_t v) {
    std::vector<Vec3f> dirs(W);
    std::vector<float> t_hit;
    const std::size_t row0 = v * W;
    for (int u = 0; u < W; ++u) dirs[u] = R * unit_rays_C_[row0 + u];
    // Cast from the optical centre (t = 0): surfaces nearer than min range give no return but
    // still hide what is behind them, as on the real sensor.
    caster_.castRays(T_W_C.translation(), dirs, 0.0, t_max_, t_hit, 1);
    if (geometry) {
      std::vector<unsigned char> hit(W, 0);
      geometry->castRays(o, dirs.data(), dirs.size(), t_hit.data(), hit.data());
      row_geometry[v] = static_cast<std::size_t>(std::count(hit.begin(), hit.end(), 1));
    }
    Rng row_rng = frame_rng.fork(v);
    // One distribution per row keeps the second value of each polar-method pair (Rng::normal
    // builds a fresh distribution per call and throws it away).
    std::normal_distribution<double> gauss(0.0, 1.0);
    auto& pts = row_points[v];
    pts.reserve(W);
    for (int u = 0; u < W; ++u) {
      const float t = t_hit[u];
      const float rz = ray_z_[row0 + u];
      const float z = t * rz;  // +inf when nothing was hit
      if (z > max_r) {
        // No return: nothing there, or beyond range. A too-near surface (below) adds nothing.
        if (report_no_return_) row_no_return[v].push_back(o + dirs[u] * (max_r / rz));
        continue;
      }
      if (z < min_r) continue;
      float z_meas = z;
      if (noise_.enabled) z_meas = static_cast<float>(z + noise_.sigma(z) * gauss(row_rng.engine()));
      if (!(z_meas > 0)) continue;
      f.depth.depth_m[row0 + u] = z_meas;
      pts.push_back(o + dirs[u] * (z_meas / rz));
    }
  });

  std::size_t total = 0;
  for (const auto& r : row_points) total += r.size();
  f.cloud.points_W.reserve(total);
  for (const auto& r : row_points) f.cloud.points_W.insert(f.cloud.points_W.end(), r.begin(), r.end());
  for (const auto& r : row_no_return) f.cloud.no_return_W.insert(f.cloud.no_return_W.end(), r.begin(), r.end());
  for (const std::size_t g : row_geometry) f.geometry_pixels += g;
  return f;
}

}  // namespace nbv::sensor_sim

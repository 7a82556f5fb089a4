#pragma once
// Simulated RGB-D depth: one Embree ray per pixel against the scene, the Kinect axial noise model
// of Nguyen, Izadi and Lovell (2012), sigma(z) = 0.0012 + 0.0019 (z - 0.4)^2 m, seeded.

#include <string>
#include <vector>

#include "nbv/core/point_cloud.hpp"
#include "nbv/core/rng.hpp"
#include "nbv/core/config.hpp"
#include "nbv/scene/ray_caster.hpp"
#include "nbv/sensor/camera.hpp"

namespace nbv::sensor_sim {

/// Axial depth noise, sigma(z) = a + b (z - c)^2 metres. On by default.
struct DepthNoise {
  bool enabled = true;
  double a_m = 0.0012;
  double b_per_m = 0.0019;
  double c_m = 0.4;
  double sigma(double z_m) const { return a_m + b_per_m * (z_m - c_m) * (z_m - c_m); }

  /// Throws InputError "<where>: <key>: ..." for the first value its declaration rejects.
  void validate(const std::string& where) const;
};

/// The `noise:` section, one line per field (nbv/core/config.hpp).
template <class V>
void declare(V& v, DepthNoise& c) {
  using config::Check;
  v("enabled", c.enabled, "simulate the Kinect's axial depth noise");
  v("a_m", c.a_m, "sigma(z) = a_m + b_per_m (z - c_m)^2, m", Check::atLeast(0));
  v("b_per_m", c.b_per_m, "see a_m, 1/m", Check::atLeast(0));
  v("c_m", c.c_m, "see a_m, m");
}
/// Errors in a file name the key path ("noise.a_m").
constexpr config::ErrorStyle errorStyle(const DepthNoise*) { return config::ErrorStyle::KeyPath; }

/// Reads a `noise:` section (enabled, a_m, b_per_m, c_m).
DepthNoise loadDepthNoise(const YamlReader& section);

/// Row-major depth image in metres; 0 means "no return" in the image only (never in a cloud).
struct DepthImage {
  int width = 0, height = 0;
  std::vector<float> depth_m;
  float at(int u, int v) const { return depth_m[static_cast<std::size_t>(v) * width + u]; }
  std::size_t validCount() const;
};

/// One rendered frame: the depth image and the matching world-frame cloud.
struct Frame {
  Isometry3 T_W_C;
  DepthImage depth;
  /// points_W: only pixels with a return; origin_W = camera optical centre; no_return_W: the
  /// no-return pixels' rays when the renderer clears them (DepthRenderer's report_no_return).
  PointCloud cloud;
  /// Pixels whose first surface was the FrameGeometry's (the robot's own links), whether or not
  /// they gave a point (a link nearer than min range hides the scene but returns nothing).
  std::size_t geometry_pixels = 0;
};

/// Geometry that changes from frame to frame, cast after the scene's static BVH in the same
/// frame: the robot's own links at the frame's joint state (nbv::simulation::ArmGeometry). Keeps
/// the scene's BVH untouched, so a moving arm costs no rebuild.
class FrameGeometry {
 public:
  virtual ~FrameGeometry() = default;
  /// For each of the n unit directions from origin_W: when the geometry is hit at a distance
  /// t < t_hit[i], sets t_hit[i] = t and hit[i] = 1 (both left alone otherwise). Called
  /// concurrently for different rows: must be const-safe.
  virtual void castRays(const Vec3f& origin_W, const Vec3f* dirs_W, std::size_t n, float* t_hit,
                        unsigned char* hit) const = 0;
};

/// Renders depth frames of a scene. Thread safety: render() is const; concurrent calls are safe
/// when each passes its own Rng.
class DepthRenderer {
 public:
  /// report_no_return: the frames carry their no-return pixels' rays, for the map to clear
  /// (sensor.no_return: clear_to_max_range) or the learning to read (learning.no_return); see
  /// ExplorationConfig::reportsNoReturn.
  DepthRenderer(const scene::RayCaster& caster, sensor::CameraIntrinsics intrinsics, DepthNoise noise,
                unsigned threads = 0, bool report_no_return = false);
  /// Renders from camera pose T_W_C. Pixels whose true depth is outside [min_range, max_range]
  /// or that hit nothing give no point. With report_no_return, each pixel that hit nothing or
  /// whose surface lies beyond max range adds its ray's end at depth max_range_m (on the noise-free
  /// ray) to cloud.no_return_W; a surface nearer than min range adds nothing (it hides what lies
  /// behind it). Noise is drawn per pixel from a stream derived from rng, so the result does not
  /// depend on the thread count. `geometry` (optional) is cast with the scene: the nearer wins.
  Frame render(const Isometry3& T_W_C, Rng& rng, const FrameGeometry* geometry = nullptr) const;
  bool reportsNoReturn() const { return report_no_return_; }
  const sensor::CameraIntrinsics& intrinsics() const { return intr_; }

 private:
  const scene::RayCaster& caster_;
  sensor::CameraIntrinsics intr_;
  DepthNoise noise_;
  unsigned threads_;
  bool report_no_return_;
  std::vector<Vec3f> unit_rays_C_;  // per pixel, precomputed
  std::vector<float> ray_z_;        // z component of each unit ray (depth = t * z)
  float t_max_ = 0;                 // longest ray length that can still be within max range
};

/// Writes a 16-bit grayscale PNG of depth in millimetres (0 = no return). Throws InputError on
/// write failure.
void writeDepthPng(const std::string& path, const DepthImage& depth);

}  // namespace nbv::sensor_sim

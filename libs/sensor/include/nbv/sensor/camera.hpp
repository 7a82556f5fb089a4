#pragma once
// Pinhole depth camera model and its view frustum. The camera frame C is the optical frame
// (REP-103: z forward, x right, y down). Range limits are on depth (z in C), as a structured-light
// sensor reports it.

#include <cmath>
#include <optional>
#include <vector>

#include "nbv/core/types.hpp"
#include "nbv/core/config.hpp"

namespace nbv::sensor {

/// Intrinsics and range of a pinhole depth camera. Defaults: 640x480, 58 x 45 degrees FOV,
/// 0.3 to 3.5 m (a structured-light RGB-D class sensor).
struct CameraIntrinsics {
  int width = 640;
  int height = 480;
  double fx = 0, fy = 0, cx = 0, cy = 0;  ///< pixels; set by fromFov or given explicitly
  double min_range_m = 0.3;
  double max_range_m = 3.5;

  /// Focal lengths from horizontal/vertical FOV in degrees, principal point at the image centre.
  static CameraIntrinsics fromFov(int width, int height, double hfov_deg, double vfov_deg,
                                  double min_range_m = 0.3, double max_range_m = 3.5);
  /// The documented default camera.
  static CameraIntrinsics defaults() { return fromFov(640, 480, 58.0, 45.0); }

  /// Direction in C through the centre of the pixel with indices (u, v), scaled so that z = 1.
  /// The centre is at (u + 0.5, v + 0.5) in the continuous image coordinates of project(): pass
  /// the indices, not the centre.
  Vec3 pixelRay(double u, double v) const;
  /// pixelRay of every `stride`-th pixel per axis from (0, 0), row by row: the one pixel grid of
  /// the renderer (stride 1) and the per-pixel evaluators.
  std::vector<Vec3> pixelRays(int stride = 1) const;
  /// Projects p_C to pixel coordinates (continuous); nullopt when behind the camera.
  std::optional<Eigen::Vector2d> project(const Vec3& p_C) const;
  double hfovRad() const;
  double vfovRad() const;
  /// Throws InputError naming the field when a value is unusable (non-positive size, fx, range...).
  void validate(const std::string& where) const;
};

/// The intrinsics as the file states them (the `camera:` section). The reader also accepts
/// hfov_deg/vfov_deg in place of fx/fy/cx/cy (loadIntrinsics); the dump writes the focal lengths.
template <class V>
void declare(V& v, CameraIntrinsics& c) {
  using config::Check;
  // 8192 px a side caps one frame at 67 M rays (a few GB of points): a larger image is a typo.
  v("width", c.width, "image width, pixels (at most 8192)", Check::range(1, 8192));
  v("height", c.height, "image height, pixels (at most 8192)", Check::range(1, 8192));
  v("fx", c.fx, "focal length x, pixels (or give hfov_deg and vfov_deg, degrees, for fx/fy/cx/cy)", Check::above(0).finite());
  v("fy", c.fy, "focal length y, pixels", Check::above(0).finite());
  v("cx", c.cx, "principal point x, pixels (default: image centre)", Check().finite());
  v("cy", c.cy, "principal point y, pixels (default: image centre)", Check().finite());
  v("min_range_m", c.min_range_m, "nearest valid depth, m (also Algorithm 1's near plane)", Check::above(0).finite());
  v("max_range_m", c.max_range_m, "farthest valid depth, m");
  v.rule("max_range_m", c.max_range_m > c.min_range_m && std::isfinite(c.max_range_m),
         "must be finite and > min_range_m (" + config::num(c.min_range_m) + "), got " + config::num(c.max_range_m));
}

/// Reads a `camera:` section: width, height, then either fx/fy/cx/cy or hfov_deg/vfov_deg,
/// min_range_m, max_range_m. Unknown keys are errors.
CameraIntrinsics loadIntrinsics(const YamlReader& section);

/// The camera's view volume in the world: image bounds and depth in [min_range, max_range].
/// Thread safety: immutable after construction.
class Frustum {
 public:
  Frustum(const CameraIntrinsics& intrinsics, const Isometry3& T_W_C);
  /// True when p_W projects inside the image with depth in [min_range, max_range].
  bool contains(const Vec3& p_W) const;
  /// Same test for a point already in the camera frame.
  bool containsCameraPoint(const Vec3& p_C) const;
  /// World-frame bounding box of the frustum (its 8 corners), for culling.
  Aabb boundingBox() const;
  const Isometry3& T_W_C() const { return T_W_C_; }
  const Isometry3& T_C_W() const { return T_C_W_; }
  const CameraIntrinsics& intrinsics() const { return intr_; }

 private:
  CameraIntrinsics intr_;
  Isometry3 T_W_C_, T_C_W_;
  // Image-plane half-extents at z = 1, for a projection-free test.
  double x_min_, x_max_, y_min_, y_max_;
};

}  // namespace nbv::sensor

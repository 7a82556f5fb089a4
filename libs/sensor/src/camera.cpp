#include "nbv/sensor/camera.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "nbv/core/error.hpp"

namespace nbv::sensor {

namespace {
constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}
}  // namespace

CameraIntrinsics CameraIntrinsics::fromFov(int width, int height, double hfov_deg, double vfov_deg,
                                           double min_range_m, double max_range_m) {
  CameraIntrinsics c;
  c.width = width;
  c.height = height;
  c.fx = 0.5 * width / std::tan(0.5 * hfov_deg * kDegToRad);
  c.fy = 0.5 * height / std::tan(0.5 * vfov_deg * kDegToRad);
  c.cx = 0.5 * width;
  c.cy = 0.5 * height;
  c.min_range_m = min_range_m;
  c.max_range_m = max_range_m;
  return c;
}

Vec3 CameraIntrinsics::pixelRay(double u, double v) const {
  return Vec3((u + 0.5 - cx) / fx, (v + 0.5 - cy) / fy, 1.0);
}

std::vector<Vec3> CameraIntrinsics::pixelRays(int stride) const {
  std::vector<Vec3> rays;
  for (int v = 0; v < height; v += stride)
    for (int u = 0; u < width; u += stride) rays.push_back(pixelRay(u, v));
  return rays;
}

std::optional<Eigen::Vector2d> CameraIntrinsics::project(const Vec3& p_C) const {
  if (!(p_C.z() > 0)) return std::nullopt;
  return Eigen::Vector2d(fx * p_C.x() / p_C.z() + cx, fy * p_C.y() / p_C.z() + cy);
}

double CameraIntrinsics::hfovRad() const { return std::atan(cx / fx) + std::atan((width - cx) / fx); }
double CameraIntrinsics::vfovRad() const { return std::atan(cy / fy) + std::atan((height - cy) / fy); }

void CameraIntrinsics::validate(const std::string& where) const { config::validate(*this, where); }

CameraIntrinsics loadIntrinsics(const YamlReader& r) {
  // The declared fields, or the field of view in place of the focal lengths.
  const CameraIntrinsics fields;
  std::vector<std::string> keys = config::keysOf(fields);
  keys.insert(keys.end(), {"hfov_deg", "vfov_deg"});
  r.rejectUnknownKeys(keys);
  const CameraIntrinsics d = CameraIntrinsics::defaults();
  const int w = r.get<int>("width", d.width);
  const int h = r.get<int>("height", d.height);
  const double min_r = r.get<double>("min_range_m", d.min_range_m);
  const double max_r = r.get<double>("max_range_m", d.max_range_m);
  const bool any_f = r.has("fx") || r.has("fy") || r.has("cx") || r.has("cy");
  const bool any_fov = r.has("hfov_deg") || r.has("vfov_deg");
  if (any_f && any_fov) r.fail("hfov_deg", "give either fx/fy/cx/cy or hfov_deg/vfov_deg, not both");
  if (w <= 0) r.fail("width", "must be > 0, got " + std::to_string(w));
  if (h <= 0) r.fail("height", "must be > 0, got " + std::to_string(h));
  CameraIntrinsics c;
  if (any_f) {
    c.width = w;
    c.height = h;
    c.fx = r.require<double>("fx");
    c.fy = r.require<double>("fy");
    c.cx = r.get<double>("cx", 0.5 * w);
    c.cy = r.get<double>("cy", 0.5 * h);
    c.min_range_m = min_r;
    c.max_range_m = max_r;
  } else {
    const double hfov = r.get<double>("hfov_deg", 58.0);
    const double vfov = r.get<double>("vfov_deg", 45.0);
    if (!(hfov > 0 && hfov < 180)) r.fail("hfov_deg", "must be in (0, 180), got " + num(hfov));
    if (!(vfov > 0 && vfov < 180)) r.fail("vfov_deg", "must be in (0, 180), got " + num(vfov));
    c = CameraIntrinsics::fromFov(w, h, hfov, vfov, min_r, max_r);
  }
  c.validate(r.where());
  return c;
}

Frustum::Frustum(const CameraIntrinsics& intrinsics, const Isometry3& T_W_C)
    : intr_(intrinsics), T_W_C_(T_W_C), T_C_W_(T_W_C.inverse()) {
  x_min_ = (0.0 - intr_.cx) / intr_.fx;
  x_max_ = (intr_.width - intr_.cx) / intr_.fx;
  y_min_ = (0.0 - intr_.cy) / intr_.fy;
  y_max_ = (intr_.height - intr_.cy) / intr_.fy;
}

bool Frustum::containsCameraPoint(const Vec3& p) const {
  const double z = p.z();
  if (!(z >= intr_.min_range_m && z <= intr_.max_range_m)) return false;
  return p.x() >= x_min_ * z && p.x() <= x_max_ * z && p.y() >= y_min_ * z && p.y() <= y_max_ * z;
}

bool Frustum::contains(const Vec3& p_W) const { return containsCameraPoint(T_C_W_ * p_W); }

Aabb Frustum::boundingBox() const {
  Aabb box{Vec3::Constant(std::numeric_limits<double>::infinity()),
           Vec3::Constant(-std::numeric_limits<double>::infinity())};
  for (double z : {intr_.min_range_m, intr_.max_range_m})
    for (double x : {x_min_, x_max_})
      for (double y : {y_min_, y_max_}) {
        const Vec3 p = T_W_C_ * Vec3(x * z, y * z, z);
        box.min = box.min.cwiseMin(p);
        box.max = box.max.cwiseMax(p);
      }
  return box;
}

}  // namespace nbv::sensor

#include "nbv/sensor/sensor_config.hpp"

namespace nbv::sensor {
void SensorConfig::validate(const std::string& where) const { config::validate(*this, where); }
}  // namespace nbv::sensor

// Robot description YAML -> RobotConfig.
#include <cmath>
#include <filesystem>

#include "nbv/core/error.hpp"
#include "nbv/core/yaml.hpp"
#include "nbv/robot/robot_model.hpp"

namespace nbv::robot {

namespace {

constexpr double kDegToRad = M_PI / 180.0;

/// URDF convention: fixed-axis roll about x, then pitch about y, then yaw about z.
Mat3 rotationFromRpy(const Vec3& rpy_rad) {
  return (Eigen::AngleAxisd(rpy_rad.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(rpy_rad.y(), Vec3::UnitY()) *
          Eigen::AngleAxisd(rpy_rad.x(), Vec3::UnitX()))
      .toRotationMatrix();
}

Isometry3 readMount(const YamlReader& mount) {
  mount.rejectUnknownKeys({"position", "rpy_deg", "quaternion"});
  Isometry3 T = Isometry3::Identity();
  T.translation() = mount.requireVec3("position");
  if (T.translation().norm() > 1.0) {
    mount.fail("position", "camera more than 1 m from the flange; positions are in metres");
  }
  const bool has_rpy = mount.has("rpy_deg");
  const bool has_quat = mount.has("quaternion");
  if (has_rpy && has_quat) mount.fail("rpy_deg", "give either rpy_deg or quaternion, not both");
  if (has_rpy) {
    T.linear() = rotationFromRpy(mount.requireVec3("rpy_deg") * kDegToRad);
  } else if (has_quat) {
    const std::vector<double> q = mount.requireDoubles("quaternion");
    if (q.size() != 4) mount.fail("quaternion", "expected [w, x, y, z], got " + std::to_string(q.size()) + " values");
    const Quat quat(q[0], q[1], q[2], q[3]);
    if (std::abs(quat.norm() - 1.0) > 1e-3) {
      mount.fail("quaternion", "not a unit quaternion (norm " + std::to_string(quat.norm()) + ")");
    }
    T.linear() = quat.normalized().toRotationMatrix();
  } else {
    mount.fail("rpy_deg", "missing orientation: give rpy_deg [r, p, y] or quaternion [w, x, y, z]");
  }
  return T;
}

}  // namespace

RobotConfig loadRobotConfig(const std::string& file) {
  const YamlReader r = YamlReader::fromFile(file);
  r.rejectUnknownKeys({"urdf", "base_link", "tip_link", "camera_mount"});
  RobotConfig cfg;
  const std::string urdf = r.require<std::string>("urdf");
  std::filesystem::path urdf_path(urdf);
  if (urdf_path.is_relative()) urdf_path = std::filesystem::absolute(file).parent_path() / urdf_path;
  urdf_path = urdf_path.lexically_normal();
  if (!std::filesystem::is_regular_file(urdf_path)) r.fail("urdf", "URDF file not found: " + urdf_path.string());
  cfg.urdf_file = urdf_path.string();
  cfg.base_link = r.get<std::string>("base_link", cfg.base_link);
  cfg.tip_link = r.get<std::string>("tip_link", cfg.tip_link);
  if (cfg.base_link.empty()) r.fail("base_link", "empty link name");
  if (cfg.tip_link.empty()) r.fail("tip_link", "empty link name");
  if (r.has("camera_mount")) cfg.T_F_C = readMount(r.child("camera_mount"));
  return cfg;
}

}  // namespace nbv::robot

// Robot description YAML -> RobotConfig.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "nbv/core/error.hpp"
#include "nbv/core/yaml.hpp"
#include "nbv/robot/hand_eye.hpp"
#include "nbv/robot/robot_model.hpp"
#include "urdf_chain.hpp"
#include "nbv/core/path_checks.hpp"

namespace nbv::robot {

namespace {

constexpr double kDegToRad = M_PI / 180.0;

/// URDF convention: fixed-axis roll about x, then pitch about y, then yaw about z.
Mat3 rotationFromRpy(const Vec3& rpy_rad) {
  return (Eigen::AngleAxisd(rpy_rad.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(rpy_rad.y(), Vec3::UnitY()) *
          Eigen::AngleAxisd(rpy_rad.x(), Vec3::UnitX()))
      .toRotationMatrix();
}

/// rotationFromRpy's inverse (Eigen's z-y-x Euler angles, reordered roll, pitch, yaw).
Vec3 rpyFromRotation(const Mat3& R) {
  const Vec3 ypr = R.eulerAngles(2, 1, 0);
  return Vec3(ypr.z(), ypr.y(), ypr.x());
}

/// {position, rpy_deg | quaternion}. Offsets beyond 1 m are refused: every transform read here is
/// a rigid mount on the arm, so a larger value is a unit mistake (mm for m).
Isometry3 readTransform(const YamlReader& mount, const std::string& too_far_message) {
  mount.rejectUnknownKeys({"position", "rpy_deg", "quaternion"});
  Isometry3 T = Isometry3::Identity();
  T.translation() = mount.requireVec3("position");
  if (T.translation().norm() > 1.0) mount.fail("position", too_far_message);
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

Isometry3 readMount(const YamlReader& mount) {
  return readTransform(mount, "camera more than 1 m from the flange; positions are in metres");
}

KinematicsConfig readKinematics(const YamlReader& k) {
  k.rejectUnknownKeys({"ik", "dh", "base_link_to_dh0", "dh6_to_tip"});
  KinematicsConfig cfg;
  const std::string ik = k.get<std::string>("ik", "kdl");
  if (ik == "kdl") {
    // The DH data would be silently ignored: say so rather than let it look active.
    for (const char* key : {"dh", "base_link_to_dh0", "dh6_to_tip"}) {
      if (k.has(key)) k.fail(key, "only used with ik: ur (ik is kdl)");
    }
    return cfg;
  }
  if (ik != "ur") k.fail("ik", "unknown solver '" + ik + "': expected ur (analytic, UR-type arms) or kdl (numerical)");
  cfg.ik = IkSolver::Ur;
  const YamlReader dh = k.child("dh");
  dh.rejectUnknownKeys({"d1", "a2", "a3", "d4", "d5", "d6"});
  cfg.dh.d1 = dh.require<double>("d1");
  cfg.dh.a2 = dh.require<double>("a2");
  cfg.dh.a3 = dh.require<double>("a3");
  cfg.dh.d4 = dh.require<double>("d4");
  cfg.dh.d5 = dh.require<double>("d5");
  cfg.dh.d6 = dh.require<double>("d6");
  // The elbow solution divides by a2 * a3.
  if (cfg.dh.a2 == 0) dh.fail("a2", "must not be 0 (upper-arm length)");
  if (cfg.dh.a3 == 0) dh.fail("a3", "must not be 0 (forearm length)");
  const std::string too_far = "DH frame more than 1 m from the URDF frame; positions are in metres";
  if (k.has("base_link_to_dh0")) cfg.T_base_dh0 = readTransform(k.child("base_link_to_dh0"), too_far);
  if (k.has("dh6_to_tip")) cfg.T_dh6_tip = readTransform(k.child("dh6_to_tip"), too_far);
  return cfg;
}

}  // namespace

std::string describeTransform(const Isometry3& T) {
  const Vec3 p = T.translation();
  const Vec3 rpy = rpyFromRotation(T.linear()) / kDegToRad;
  char text[160];
  std::snprintf(text, sizeof text, "position [%.4f, %.4f, %.4f] m, rpy_deg [%.2f, %.2f, %.2f]", p.x(), p.y(), p.z(),
                rpy.x(), rpy.y(), rpy.z());
  return text;
}

std::optional<std::string> handEyeMismatch(const Isometry3& a, const std::string& a_name, const Isometry3& b,
                                           const std::string& b_name, const HandEyeTolerance& tol) {
  const double dp = (a.translation() - b.translation()).norm();
  const double da = Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() / kDegToRad;
  if (dp <= tol.position_m && da <= tol.angle_deg) return std::nullopt;
  char by[120];
  std::snprintf(by, sizeof by, " differ by %.4f m and %.2f deg (tolerance %.4f m, %.2f deg)", dp, da, tol.position_m,
                tol.angle_deg);
  return "hand-eye transforms " + a_name + " (" + describeTransform(a) + ") and " + b_name + " (" +
         describeTransform(b) + ")" + by;
}

RobotConfig loadRobotConfig(const std::string& file) {
  const YamlReader r = YamlReader::fromFile(file);
  r.rejectUnknownKeys({"urdf", "base_link", "tip_link", "camera_mount", "camera_link", "kinematics", "joint_limits"});
  RobotConfig cfg;
  cfg.file = file;
  const std::string urdf = r.require<std::string>("urdf");
  std::filesystem::path urdf_path(urdf);
  if (urdf_path.is_relative()) urdf_path = std::filesystem::absolute(file).parent_path() / urdf_path;
  urdf_path = urdf_path.lexically_normal();
  if (!isRegularFile(urdf_path)) r.fail("urdf", "URDF file not found: " + urdf_path.string());
  cfg.urdf_file = urdf_path.string();
  cfg.base_link = r.get<std::string>("base_link", cfg.base_link);
  cfg.tip_link = r.get<std::string>("tip_link", cfg.tip_link);
  if (cfg.base_link.empty()) r.fail("base_link", "empty link name");
  if (cfg.tip_link.empty()) r.fail("tip_link", "empty link name");
  // One hand-eye transform: the URDF's camera_link when named, else camera_mount; a file giving
  // both must give the same transform twice (docs/ROBOT.md, The camera mount).
  if (r.has("camera_mount")) cfg.T_F_C = readMount(r.child("camera_mount"));
  if (r.has("camera_link")) {
    const std::string camera_link = r.require<std::string>("camera_link");
    if (camera_link.empty()) r.fail("camera_link", "empty link name");
    const Isometry3 T_urdf = detail::fixedTransformBelow(cfg.urdf_file, cfg.tip_link, camera_link, "camera_link");
    if (r.has("camera_mount")) {
      if (auto differ = handEyeMismatch(cfg.T_F_C, file + " camera_mount", T_urdf,
                                        cfg.urdf_file + " " + cfg.tip_link + " -> " + camera_link))
        r.fail("camera_mount", *differ + "; give one of them, or make them agree");
    }
    cfg.T_F_C = T_urdf;
  }
  if (r.has("kinematics")) cfg.kinematics = readKinematics(r.child("kinematics"));
  if (r.has("joint_limits")) {
    const YamlReader limits = r.child("joint_limits");
    for (const std::string& joint : limits.keys()) {
      const YamlReader j = limits.child(joint);
      j.rejectUnknownKeys({"velocity", "acceleration"});
      const double v = j.get<double>("velocity", 0.0), a = j.get<double>("acceleration", 0.0);
      if (j.has("velocity") && !(v > 0 && std::isfinite(v))) j.fail("velocity", "must be finite and > 0 (rad/s)");
      if (j.has("acceleration") && !(a > 0 && std::isfinite(a))) j.fail("acceleration", "must be finite and > 0 (rad/s^2)");
      cfg.joint_limits.push_back({joint, {v, a}});
    }
  }
  return cfg;
}

}  // namespace nbv::robot

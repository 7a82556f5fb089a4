#pragma once
// Common geometric types. Frames are named in variables as T_A_B: the pose of frame B expressed
// in frame A, so p_A = T_A_B * p_B. W is the world frame, C the camera's optical frame (REP-103:
// z forward, x right, y down), F the tool flange, B the robot base. Units are metres and radians.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>

namespace nbv {

using Vec3 = Eigen::Vector3d;
using Vec3f = Eigen::Vector3f;
using Vec3i = Eigen::Vector3i;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;
using Isometry3 = Eigen::Isometry3d;
using VectorX = Eigen::VectorXd;

/// Axis-aligned box in the world frame, given by its two opposite corners (min <= max).
struct Aabb {
  Vec3 min = Vec3::Zero();
  Vec3 max = Vec3::Zero();

  Vec3 size() const { return max - min; }
  Vec3 center() const { return 0.5 * (min + max); }
  double volume() const {
    const Vec3 s = size();
    return s.x() * s.y() * s.z();
  }
  bool contains(const Vec3& p) const {
    return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
  }
  /// The box with the same centre and each side multiplied by `factor`.
  Aabb scaledAboutCenter(double factor) const {
    const Vec3 c = center();
    const Vec3 h = 0.5 * factor * size();
    return Aabb{c - h, c + h};
  }
};

/// Builds an isometry from a position and a quaternion (w, x, y, z), normalising the quaternion.
Isometry3 makeIsometry(const Vec3& position, const Quat& orientation);

/// "x y z qw qx qy qz" with 6 decimals, the format the CLI reads back with --pose.
std::string formatPose(const Isometry3& T);

}  // namespace nbv

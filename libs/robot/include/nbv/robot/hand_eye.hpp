#pragma once
// The hand-eye transform T_F_C (camera optical frame in the flange frame) has one source: the
// robot YAML's `camera_link` (a URDF link fixed below tip_link) when it names one, else its
// `camera_mount`. A file giving both must give the same transform twice (loadRobotConfig refuses
// it otherwise); a front end comparing the loaded T_F_C with another source (tf) uses the same
// test and message.

#include <optional>
#include <string>

#include "nbv/core/types.hpp"

namespace nbv::robot {

/// How far two hand-eye transforms may differ and still be the same mount.
struct HandEyeTolerance {
  double position_m = 1e-3;
  double angle_deg = 0.1;
};

/// "position [x, y, z] m, rpy_deg [r, p, y]" (URDF roll-pitch-yaw).
std::string describeTransform(const Isometry3& T);

/// nullopt when `a` and `b` agree within `tol`; otherwise a message naming both (by `a_name`,
/// `b_name` and their values) and by how much they differ.
std::optional<std::string> handEyeMismatch(const Isometry3& a, const std::string& a_name, const Isometry3& b,
                                           const std::string& b_name, const HandEyeTolerance& tol = {});

}  // namespace nbv::robot

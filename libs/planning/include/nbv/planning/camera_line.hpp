#pragma once
// The camera's straight line between two views (beyond the paper). A joint-space path, even the
// straight joint segment, swings the camera in an arc; between two views a few decimetres apart
// the camera would travel metres. When the arm can follow the straight line of its camera from
// the current view to the goal (position linear, orientation slerp), with continuous joints and
// every state collision-free, that path is what a user expects: the camera travels exactly the
// distance between the two poses (Table 1's distance) and sees the scene along the way.

#include <optional>
#include <string>
#include <vector>

#include "nbv/core/config.hpp"
#include "nbv/core/types.hpp"
#include "nbv/planning/collision_checker.hpp"
#include "nbv/robot/robot_model.hpp"

namespace nbv::planning {

/// How the straight camera line is followed (keys of the `planning:` section).
struct CameraLineConfig {
  /// Try the camera line before any joint-space planning. Off: the joint-space planner only.
  bool enabled = true;
  /// Poses along the line are solved every this many metres of camera travel...
  double step_m = 0.01;
  /// ...and every this many radians of camera rotation, whichever gives more poses.
  double step_rad = 0.03;
  /// Largest change of any joint between two successive poses of the line. A bigger change means
  /// the nearest IK solution jumped branch (a singularity on the way): the line is given up
  /// rather than followed through a flip of the wrist.
  double max_joint_step_rad = 0.3;
  /// When the straight line cannot be followed, try the curve around the base axis (radius,
  /// azimuth and height linear): the way the arm swings, still far shorter than a joint-space arc.
  bool around_base = true;

  void validate(const std::string& where) const;
};

/// The camera line's keys, flat in the `planning:` section (nbv/core/config.hpp).
template <class V>
void declare(V& v, CameraLineConfig& c) {
  using config::Check;
  v("camera_line", c.enabled, "try the straight camera line before joint-space planning");
  v("camera_line_step_m", c.step_m, "line poses every this many metres of camera travel", Check::above(0).finite());
  v("camera_line_step_rad", c.step_rad, "...and every this many radians of camera rotation", Check::above(0).finite());
  v("camera_line_max_joint_step_rad", c.max_joint_step_rad,
    "largest joint change between two line poses (more: an IK branch jump, the line is given up)",
    Check::above(0).finite());
  v("camera_line_around_base", c.around_base, "when the straight line fails, try the curve around the base axis");
}

/// The dense joint path that moves the camera along the straight line from cameraPose(start)
/// to cameraPose(goal) (else, with around_base, along the curve around the base axis), with no joint moving more than interpolation_step_rad between two states
/// and every state valid for `checker`; nullopt when no such path exists (a pose on the line out
/// of reach, a branch jump, a collision). The path ends at `goal` when the line arrives in its IK
/// branch, else at the configuration of the branch the line followed, which places the camera at
/// the same pose (the view is a camera pose, not a configuration). Deterministic; thread-safe.
std::optional<std::vector<VectorX>> cameraLinePath(const robot::RobotModel& robot, const CollisionChecker& checker,
                                                   const VectorX& start, const VectorX& goal,
                                                   double interpolation_step_rad, const CameraLineConfig& config);

}  // namespace nbv::planning

#pragma once
// Waiting for a controller-driven arm to follow a joint path, judged from its measured joints
// alone: the arm interface of both ROS front ends (ros/nbv_explorer, ros2/node) sends the path to
// its controller and then runs this loop over its own joint_states, clock and fault checks.

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "nbv/core/types.hpp"

namespace nbv::trajectory {

/// The defaults are both ROS nodes' (their ~goal_tolerance_rad, ~stall_timeout_s,
/// ~joint_states_timeout parameters and options).
struct FollowLimits {
  double goal_tolerance_rad = 0.01;  ///< arrived when every joint is within this of the goal
  /// No progress along the path for this long = an arm fault: a move slowed by a speed slider or
  /// paused on the pendant makes no fault before this.
  double stall_timeout_s = 10.0;
  double joint_states_timeout_s = 2.0;  ///< no joint state for this long while moving = a fault
};

/// What the loop reads from the arm and its middleware, each called once per poll in this order:
/// `fault` (a reason to stop now, "" to go on: a preempted goal, the controller's own error), then
/// `last_joints_s` (when the latest joint state arrived), then `joints` (that configuration).
/// `now_s` is the clock of both timeouts (the one last_joints_s reads). `wait` sleeps between
/// polls (empty: 5 ms). `arrived` (may be empty) runs once the goal is reached, before the
/// waypoints not yet passed are reported.
struct MeasuredArm {
  std::function<std::string()> fault;
  std::function<double()> last_joints_s;
  std::function<VectorX()> joints;
  std::function<double()> now_s;
  std::function<void()> wait;
  std::function<void()> arrived;
};

struct Following {
  bool arrived = false;
  std::size_t reached = 0;  ///< the furthest waypoint passed (path.size() - 1 when arrived)
  std::string stopped;      ///< why the arm did not arrive (the fault, or the stall with its figures)
};

/// Follows `path` (not empty) as measured: progress is what the joints show, not a schedule, so a
/// controller slowed by a speed slider, or paused, is waited for as long as the arm keeps moving
/// along the path (a waypoint passed) or towards the goal (its largest joint error shrinks by more
/// than 1e-3 rad). A waypoint is passed when it is the nearest (max-norm) of those not yet passed;
/// the goal is passed on arrival only. at_waypoint (may be empty) is called with 0 first, then
/// with each waypoint index once, in order, as it is passed, and with the goal's on arrival; the
/// time spent in it does not count as a stall.
/// @return arrived, or the first non-empty `fault`, or a silent arm (no joint state for
///         joint_states_timeout_s), or a stall: no progress for `stall_timeout_s`, named with the
///         waypoint reached and the goal error
Following followMeasured(const std::vector<VectorX>& path, const FollowLimits& limits, const MeasuredArm& arm,
                         const std::function<void(std::size_t)>& at_waypoint);

}  // namespace nbv::trajectory

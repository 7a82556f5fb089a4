#include "nbv/trajectory/path_following.hpp"

#include <chrono>
#include <cstdio>
#include <limits>
#include <thread>

namespace nbv::trajectory {

Following followMeasured(const std::vector<VectorX>& path, const FollowLimits& limits, const MeasuredArm& arm,
                         const std::function<void(std::size_t)>& at_waypoint) {
  Following out;
  const std::size_t last = path.size() - 1;
  std::size_t& reached = out.reached;
  if (at_waypoint) at_waypoint(0);
  double last_progress = arm.now_s();
  double best_goal_error = std::numeric_limits<double>::infinity();
  constexpr double kProgressRad = 1e-3;
  for (;;) {
    if (std::string why = arm.fault(); !why.empty()) {
      out.stopped = why;
      return out;
    }
    if (arm.now_s() - arm.last_joints_s() > limits.joint_states_timeout_s) {
      out.stopped = "no joint_states for " + std::to_string(limits.joint_states_timeout_s) + " s while moving";
      return out;
    }
    const VectorX q = arm.joints();
    const double goal_error = (q - path.back()).cwiseAbs().maxCoeff();
    if (goal_error <= limits.goal_tolerance_rad) break;
    std::size_t nearest = reached;
    double nearest_d = (path[reached] - q).cwiseAbs().maxCoeff();
    for (std::size_t i = reached + 1; i < last; ++i) {
      const double d = (path[i] - q).cwiseAbs().maxCoeff();
      if (d < nearest_d) nearest_d = d, nearest = i;
    }
    bool progressed = false;
    if (goal_error < best_goal_error - kProgressRad) best_goal_error = goal_error, progressed = true;
    // The loop decides at each waypoint whether a frame is due; a frame is placed by tf at its own
    // stamp, wherever the arm really was.
    while (reached < nearest) {
      progressed = true;
      ++reached;
      if (at_waypoint) at_waypoint(reached);
    }
    if (progressed) last_progress = arm.now_s();
    if (arm.now_s() - last_progress > limits.stall_timeout_s) {
      char buf[320];
      std::snprintf(buf, sizeof buf,
                    "the arm did not reach the goal: no progress along the path for stall_timeout_s %.2f s (at "
                    "waypoint %zu of %zu, largest joint error to the goal %.4f rad > goal_tolerance_rad %.4f)",
                    limits.stall_timeout_s, reached, last, goal_error, limits.goal_tolerance_rad);
      out.stopped = buf;
      return out;
    }
    if (arm.wait)
      arm.wait();
    else
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (arm.arrived) arm.arrived();
  while (reached + 1 < last && at_waypoint) at_waypoint(++reached);
  reached = last;
  out.arrived = true;
  if (at_waypoint && last > 0) at_waypoint(last);
  return out;
}

}  // namespace nbv::trajectory

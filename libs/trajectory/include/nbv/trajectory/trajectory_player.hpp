#pragma once
// Time interpolation of a joint trajectory with the semantics of ros_control's
// joint_trajectory_controller: the arm starts from where it is when the command arrives, reaches
// point i at start + time_from_start[i], quintic segments when every point carries velocities and
// accelerations, cubic (Hermite) ones when every point carries velocities, linear ones otherwise,
// and holds the last point. Free of ROS: the controller both simulators (ros/nbv_sim, ros2/sim)
// stand in for.

#include <string>
#include <vector>

#include "nbv/core/types.hpp"
#include "nbv/trajectory/time_parameterisation.hpp"

namespace nbv::trajectory {

/// One knot: time (s, relative to the trajectory's start), positions and optional velocities.
struct TrajectoryKnot {
  double t = 0;
  VectorX q;
  VectorX qd;  ///< empty: not given
  VectorX qdd;  ///< empty: not given
};

/// The state the player commands at a time.
struct TrajectorySample {
  VectorX q, qd, qdd;  ///< qdd: zero unless the segments are quintic
  bool done = false;  ///< past the last knot: holding its position
};

/// Plays one trajectory. Not thread-safe (the simulator's control loop owns it).
class TrajectoryPlayer {
 public:
  /// Starts from (q_now, qd_now) at time t_now (same clock as the knots) through `knots`; knots
  /// at or before t_now are skipped as already past (the controller's rule for a late start).
  /// Returns an empty string on success, else why the trajectory was refused (nothing changes).
  std::string start(double t_now, const VectorX& q_now, const VectorX& qd_now, std::vector<TrajectoryKnot> knots);
  /// The commanded state at time t (t >= the start time).
  TrajectorySample sample(double t) const;
  bool active() const { return !knots_.empty(); }
  void clear() { knots_.clear(); }
  /// Time of the last knot (meaningful while active()).
  double endTime() const { return knots_.empty() ? 0.0 : knots_.back().t; }

 private:
  std::vector<TrajectoryKnot> knots_;  // knots_[0] = the state at the start
  trajectory::Trajectory quintic_;     // the knots, for Interpolation::Quintic
  enum class Interpolation { Linear, Cubic, Quintic } interpolation_ = Interpolation::Linear;
};

}  // namespace nbv::trajectory

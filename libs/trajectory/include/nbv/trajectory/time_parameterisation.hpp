#pragma once
// Time parameterisation of the planner's joint path for a position-controlled arm (issue 25): a
// trajectory a controller accepts (ros_control's joint_trajectory_controller, libfranka, a UR's
// scaled controller), with every point carrying positions, velocities and accelerations, starting
// and ending at rest, within per-joint velocity and acceleration limits.
//
// Method. The path is followed exactly: the planner validated its straight joint-space segments
// (and nothing else) against the map, so no corner is blended (TOTG, Kunz & Stilman 2012, cuts
// corners within a tolerance; that would leave the validated path). On a piecewise-linear path
// the joint velocity direction jumps at every corner, so under finite acceleration the arm has to
// be at rest there (the reason TOTG blends at all); consecutive collinear waypoints (the planner's
// dense interpolation of one segment) form one straight run. Each run gets a synchronised
// rest-to-rest profile along its path parameter s in [0, 1]: an acceleration phase whose path
// acceleration is the bump A * 4u(1-u) (u = phase time fraction; zero at both ends, peak A), a
// cruise at the run's speed limit when the run is long enough, and the mirrored deceleration.
// The bump rather than a trapezoid's step makes the acceleration continuous, so every point's
// acceleration is the one the motion has on both sides of it, and the profile is a polynomial of
// degree <= 4 between points: the quintic a joint_trajectory_controller fits through the points'
// positions, velocities and accelerations reproduces the motion exactly, limits included. Peak
// speed and acceleration of joint j on a run D = q_end - q_start are |D_j| * ds/dt and
// |D_j| * d2s/dt2, so taking the run's limits as min_j v_j / |D_j| and min_j a_j / |D_j| keeps
// every joint within its own limit and the slowest joint saturated. It costs 1.5x a trapezoid's
// ramp time for the continuity (bench_trajectory measures the durations).

#include <cstddef>
#include <vector>

#include "nbv/core/types.hpp"

namespace nbv::trajectory {

/// Per-joint limits, one value per joint, positive. A velocity may be +infinity (the URDF gives
/// none); an acceleration must be finite.
struct JointLimits {
  VectorX max_velocity;      ///< rad/s (m/s for a prismatic joint)
  VectorX max_acceleration;  ///< rad/s^2 (m/s^2)
};

/// One trajectory point: time from the start, positions, velocities, accelerations.
struct TrajectoryPoint {
  double t = 0;
  VectorX q, qd, qdd;
};

struct Trajectory {
  std::vector<TrajectoryPoint> points;  ///< points[0] at t = 0, the path's first waypoint, at rest
  /// For each path waypoint, the index in `points` of the point at it (the trajectory passes
  /// every waypoint at points[waypoint_point[i]].t).
  std::vector<std::size_t> waypoint_point;
  double duration() const { return points.empty() ? 0.0 : points.back().t; }
};

struct ParameteriseOptions {
  /// Two consecutive segments belong to one straight run when their directions differ by less
  /// than this (radians, in joint space); at a larger angle the arm stops at the waypoint.
  double collinear_angle_rad = 1e-4;
  /// Extra points so that no two consecutive points are further apart in time (s): controllers
  /// that interpolate linearly or cubically stay close to the motion too. <= 0: none.
  double max_point_spacing_s = 0.1;
};

/// Times `path` (the first element is where the arm is) as described at the top of this file.
/// @param path     joint waypoints, each of size dof; consecutive duplicates are allowed (passed at
///                 the same time)
/// @param limits   per-joint velocity and acceleration limits the whole motion stays within
/// @return the points, strictly increasing in time, the first and the last at rest (zero velocity
///         and acceleration); a single-waypoint path gives one point at t = 0
/// @throws InputError naming the waypoint or the joint on an empty path, a waypoint of the wrong
///         size or not finite, or a limit that is not positive (or, for accelerations, not finite)
Trajectory parameterise(const std::vector<VectorX>& path, const JointLimits& limits,
                        const ParameteriseOptions& options = {});

/// The state at time t by quintic Hermite interpolation between the points around t (each
/// point's positions, velocities and accelerations): what ros_control's joint_trajectory
/// controller commands for the same points. Before the start the first point, after the end the
/// last one (velocity and acceleration as stored, i.e. at rest for parameterise()'s output).
/// @pre traj.points is not empty and strictly increasing in time
TrajectoryPoint sampleQuintic(const Trajectory& traj, double t);

}  // namespace nbv::trajectory

#pragma once
// Joint-space motion planning against the occupancy map (the "planning" box of the paper's Fig. 1:
// the arm moves to the chosen view): the straight segment if it is free, else OMPL's RRT-Connect
// (or an asymptotically optimal planner) and shortcutting to convergence. OMPL stays in the .cpp.

#include <cstdint>
#include <string>
#include <vector>

#include "nbv/core/types.hpp"
#include "nbv/core/config.hpp"
#include "nbv/map/occupancy_map.hpp"
#include "nbv/planning/camera_line.hpp"
#include "nbv/planning/collision_checker.hpp"
#include "nbv/robot/robot_model.hpp"

namespace nbv::planning {

/// Planner parameters (YAML section `planning:`; the CollisionConfig keys sit in the same section).
struct PlannerConfig {
  /// Wall-clock limit of the sampling planner per plan. RRT-Connect stops at its first solution,
  /// so this is only an upper bound for it; the asymptotically optimal planners run for all of it.
  double time_limit_s = 3.0;
  double range_rad = 0;                ///< planner range (L2 in joint space); 0 = OMPL default (0.2 x extent)
  /// OMPL motion-check resolution as a fraction of the joint space's extent (L2 diagonal).
  double validity_resolution = 0.005;
  /// The final path is interpolated so that no joint moves more than this between two states,
  /// and every one of those states is checked.
  double interpolation_step_rad = 0.02;
  /// Shorten the planner's path (see shortcut_rounds_max). Off: the raw planner path.
  bool simplify = true;
  /// "rrt_connect" (default: fastest to a first path, and with the shortcutting below the
  /// shortest for the same compute in docs/PLANNING.md's measurement; reproducible), "rrt_star"
  /// or "bit_star" (asymptotically optimal with a path-length objective; they run for the whole
  /// time_limit_s, so their paths depend on the machine's speed and load: not reproducible).
  std::string planner = "rrt_connect";
  /// Check the straight joint-space segment start -> goal (with the same dense motion check as
  /// everything else, unknown space included) before running the planner; if it is free it is the
  /// path. Default on: it is the shortest joint path there is, and one motion check is far cheaper
  /// than a planner run (0.3 vs 4.8 ms in the measurement).
  bool try_direct = true;
  /// Shortcutting rounds (100 random shortcuts between points anywhere on the path each) after the
  /// planner, until a round shortens the path by less than shortcut_tolerance. 0 = one
  /// PathSimplifier::simplifyMax, the behaviour before. 20: the measured plans converge after 2-5
  /// rounds, so the tolerance decides and this only bounds the work deterministically.
  int shortcut_rounds_max = 20;
  /// A round that shortens the joint-space path by less than this fraction of its length ends
  /// the shortcutting. 0.5 %: 100 rounds with no tolerance gain only 1 % more, for 8x the time.
  double shortcut_tolerance = 0.005;
  /// Safety net only: the shortcutting stops after this wall-clock time even if it has not
  /// converged (and the plan's message says so; such a path is no longer reproducible). The
  /// measured rounds take milliseconds, so at 1 s it should never trigger.
  double shortcut_time_limit_s = 1.0;
  /// Beyond the paper: first try moving the camera along the straight line to the goal view
  /// (camera_line.hpp); keys camera_line, camera_line_step_m, camera_line_step_rad,
  /// camera_line_max_joint_step_rad. The line may end in another IK branch than the goal
  /// configuration, at the same camera pose.
  CameraLineConfig camera_line;
  CollisionConfig collision;

  void validate(const std::string& where) const;
};

/// The `planning:` section: the planner's keys, then the camera line's and the collision
/// checker's, flat in the same section (nbv/core/config.hpp).
template <class V>
void declare(V& v, PlannerConfig& c) {
  using config::Check;
  v("time_limit_s", c.time_limit_s, "wall-clock limit of the sampling planner per plan, s", Check::above(0).finite());
  v("range_rad", c.range_rad, "planner range (L2 in joint space); 0 = OMPL default", Check::atLeast(0).finite());
  v("validity_resolution", c.validity_resolution, "motion-check resolution, fraction of the joint space's extent",
    Check::range(0, 1, true, false));
  v("interpolation_step_rad", c.interpolation_step_rad, "largest joint step between two checked path states",
    Check::above(0).finite());
  v("simplify", c.simplify, "shorten the planner's path");
  v("planner", c.planner, "rrt_connect (reproducible), rrt_star or bit_star (run for all of time_limit_s)",
    Check::oneOf({"rrt_connect", "rrt_star", "bit_star"}));
  v("try_direct", c.try_direct, "try the straight joint-space segment before the planner");
  v("shortcut_rounds_max", c.shortcut_rounds_max, "shortcutting rounds; 0 = one simplifyMax", Check::atLeast(0));
  v("shortcut_tolerance", c.shortcut_tolerance, "a round shortening the path by less than this fraction ends it",
    Check::range(0, 1, false, true));
  v("shortcut_time_limit_s", c.shortcut_time_limit_s, "safety net on the shortcutting's wall-clock time, s",
    Check::above(0).finite());
  declare(v, c.camera_line);
  declare(v, c.collision);
}

/// Reads a `planning:` section; unknown keys and bad values are InputErrors naming the key.
PlannerConfig loadPlannerConfig(const YamlReader& section);

/// Outcome of a plan. Only Success carries a path.
enum class PlanStatus {
  Success,
  InvalidStart,  ///< start outside the limits or in collision
  InvalidGoal,   ///< goal outside the limits or in collision
  Timeout,       ///< the time limit passed without any solution
  Approximate,   ///< OMPL found only an approximate solution (discarded: it does not reach the goal)
  Failed,        ///< any other failure, e.g. a state of the interpolated path in collision
};
const char* toString(PlanStatus s);

struct PlanResult {
  PlanStatus status = PlanStatus::Failed;
  std::vector<VectorX> waypoints;     ///< simplified path, start first, goal last
  std::vector<VectorX> interpolated;  ///< dense path (max joint change interpolation_step_rad), all checked valid
  double planning_time_s = 0;         ///< wall clock of the whole call
  std::string message;                ///< why it failed, or a short summary
  bool camera_line = false;           ///< the camera's straight line to the goal view is the path
  bool direct = false;                ///< the straight segment start -> goal was free and is the path
  int shortcut_rounds = 0;            ///< shortcutting rounds run (0: none, or simplifyMax)
  bool ok() const { return status == PlanStatus::Success; }
};

/// Plans in the arm's joint space (RealVectorStateSpace bounded by the joint limits) with
/// CollisionChecker as OMPL's state validity checker: the direct segment, else the configured
/// planner and shortcutting. With rrt_connect, same map, start, goal and seed give the same path,
/// within a process and across processes, unless a time limit interferes (see docs/PLANNING.md).
/// Thread safety: plan() is const and may run concurrently. The robot model must outlive the
/// planner.
class MotionPlanner {
 public:
  /// InputError on a bad config.
  MotionPlanner(const robot::RobotModel& robot, PlannerConfig config);

  /// Plans from start to goal through the map. Sizes must equal robot.dof() (std::invalid_argument).
  /// Expected failures are statuses, never exceptions.
  PlanResult plan(const map::OccupancyMap& map, const VectorX& start, const VectorX& goal,
                  std::uint64_t seed) const;
  /// Same, with a collision checker already built on the map (lets a caller reuse one snapshot).
  PlanResult plan(const CollisionChecker& checker, const VectorX& start, const VectorX& goal,
                  std::uint64_t seed) const;

  const PlannerConfig& config() const { return config_; }

 private:
  const robot::RobotModel* robot_;
  PlannerConfig config_;
};

}  // namespace nbv::planning

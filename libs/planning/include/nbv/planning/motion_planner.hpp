#pragma once
// Joint-space motion planning against the occupancy map (the "planning" box of the paper's Fig. 1:
// the arm moves to the chosen view): the straight segment if it is free, else OMPL's RRT-Connect
// (or an asymptotically optimal planner) and shortcutting to convergence. OMPL stays in the .cpp.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "nbv/core/types.hpp"
#include "nbv/core/config.hpp"
#include "nbv/core/registry.hpp"
#include "nbv/map/occupancy_map.hpp"
#include "nbv/planning/camera_line.hpp"
#include "nbv/planning/collision_checker.hpp"
#include "nbv/robot/robot_model.hpp"

namespace nbv::planning {

/// One `planning.planner`: an OMPL geometric planner (its allocator stays in motion_planner.cpp, with
/// OMPL).
struct PlannerEntry {
  std::string name;
  std::string description;  ///< one line, for listings and docs
  /// Optimises joint-space path length and runs for the whole time_limit_s, so its paths depend
  /// on the machine's speed and load (not reproducible); false: stops at its first solution.
  bool optimizing = false;
};
/// Every planner, in listing order; the allowed values of `planning.planner` are read from it.
const Registry<PlannerEntry>& planners();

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
  /// A name of planners(). The default, RRT-Connect, is reproducible and, with the shortcutting
  /// below, gives the shortest paths for the same compute (docs/PLANNING.md).
  std::string planner = "rrt_connect";
  /// Check the straight joint-space segment start -> goal (with the same dense motion check as
  /// everything else, unknown space included) before running the planner; if it is free it is the
  /// path. Default on: it is the shortest joint path there is, and one motion check is far cheaper
  /// than a planner run (docs/PLANNING.md).
  bool try_direct = true;
  /// Shortcutting rounds (100 random shortcuts between points anywhere on the path each) after the
  /// planner, until a round shortens the path by less than shortcut_tolerance. 0 = one
  /// PathSimplifier::simplifyMax. A bound on the work that keeps it deterministic; the tolerance is
  /// what ends it in practice (docs/PLANNING.md).
  int shortcut_rounds_max = 20;
  /// A round that shortens the joint-space path by less than this fraction of its length ends
  /// the shortcutting (the choice of 0.5 % is in docs/PLANNING.md).
  double shortcut_tolerance = 0.005;
  /// Optional safety net: the shortcutting stops after this wall-clock time even if it has not
  /// converged (and the plan's message says so; such a path is no longer reproducible). 0, the
  /// default: no clock, shortcut_rounds_max bounds the work. A clock made the runs depend on the
  /// machine's load: a busy machine cut rounds a quiet one finished (docs/PLANNING.md).
  double shortcut_time_limit_s = 0;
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
  v("planner", c.planner, "the OMPL planner; the optimizing ones run for all of time_limit_s (docs/PLANNING.md)",
    Check::oneOf(planners().names()));
  v("try_direct", c.try_direct, "try the straight joint-space segment before the planner");
  v("shortcut_rounds_max", c.shortcut_rounds_max, "shortcutting rounds; 0 = one simplifyMax", Check::atLeast(0));
  v("shortcut_tolerance", c.shortcut_tolerance, "a round shortening the path by less than this fraction ends it",
    Check::range(0, 1, false, true));
  v("shortcut_time_limit_s", c.shortcut_time_limit_s,
    "optional safety net on the shortcutting's wall-clock time, s; 0 = none (reproducible)", Check::atLeast(0).finite());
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
  NotTried,      ///< no plan was made (a candidate's record before or without one); plan() never returns it
};
/// The status's name in run files ("success", "invalid_start", ..., "not_tried").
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
  const robot::RobotModel& robot() const { return *robot_; }

 private:
  const robot::RobotModel* robot_;
  PlannerConfig config_;
};

// ---- The parts of a plan, OMPL's lifecycle (ompl::base::Planner: setup(), then
// solve(PlannerTerminationCondition) per problem): set-up once per collision snapshot
// (PlanningSession), solve (PlanningSession::solve), post-process (shorten, densifyPath,
// firstInvalidState). MotionPlanner::plan runs them in that order; each is tested alone
// (tests/unit/planning/test_plan_lifecycle.cpp).

/// The raw path of a solve, before post-processing.
struct SolveResult {
  PlanStatus status = PlanStatus::Failed;
  std::string message;             ///< why it failed
  std::vector<VectorX> waypoints;  ///< start first, goal last (Success only)
  bool direct = false;             ///< the straight segment start -> goal was free and is the path
};

/// The shortened path and how the shortening went.
struct ShortcutResult {
  std::vector<VectorX> waypoints;
  int rounds = 0;        ///< shortcutting rounds run (0: none, or one simplifyMax)
  bool cut_off = false;  ///< shortcut_time_limit_s stopped it before convergence (not reproducible)
};

/// The dense check of segment a -> b (b included, a assumed valid).
using SegmentCheck = std::function<bool(const VectorX& a, const VectorX& b)>;

/// One motion problem after another over one collision snapshot. The constructor is the set-up:
/// the joint space bounded by the robot's limits, `checker` as the state validity check and the
/// dense motion check (states of densifyPath's interpolation) as OMPL's motion validator. Not
/// thread-safe (OMPL's space and validator are shared by its solves); `planner` and `checker`
/// must outlive it.
class PlanningSession {
 public:
  PlanningSession(const MotionPlanner& planner, const CollisionChecker& checker);
  ~PlanningSession();
  PlanningSession(const PlanningSession&) = delete;
  PlanningSession& operator=(const PlanningSession&) = delete;

  /// The whole plan: start and goal checked, the camera line (when enabled), solve, then shorten,
  /// densifyPath and firstInvalidState. Sizes must equal the robot's dof (std::invalid_argument).
  /// @return as MotionPlanner::plan.
  PlanResult plan(const VectorX& start, const VectorX& goal, std::uint64_t seed);

  /// The straight segment when try_direct and it is free, else the configured planner within
  /// time_limit_s. Every random draw derives from `seed` (samplers numbered in OMPL's allocation
  /// order), so with rrt_connect the same snapshot, ends and seed give the same path.
  /// @return Success with the raw path, or the status OMPL's outcome maps to.
  SolveResult solve(const VectorX& start, const VectorX& goal, std::uint64_t seed);

  /// Post-processing's first part: shortcutPath with segmentValid (shortcut_rounds_max > 0), or
  /// one OMPL PathSimplifier::simplifyMax (0); the path as it is when simplify is off or it has
  /// two states. The endpoints are kept.
  ShortcutResult shorten(std::vector<VectorX> waypoints, std::uint64_t seed) const;

  /// The dense motion check of a -> b: every state of densifyPath's interpolation after a.
  bool segmentValid(const VectorX& a, const VectorX& b) const;
  /// The largest L2 joint step between two checked states: validity_resolution x the joint
  /// space's extent (its L2 diagonal).
  double maxL2Step() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Random shortcutting between points anywhere on the path (not only its vertices), in rounds of
/// 100 tries, until a round shortens the joint-space length by less than
/// config.shortcut_tolerance, config.shortcut_rounds_max rounds ran, or (safety net)
/// config.shortcut_time_limit_s passed. A shortcut is kept only when it is shorter and every
/// segment it creates, including the kept pieces of the segments it cuts, passes `segment_valid`.
/// @param seed the plan's seed (its shortcut stream is forked from it).
/// @return the path, endpoints unchanged.
ShortcutResult shortcutPath(std::vector<VectorX> waypoints, const SegmentCheck& segment_valid,
                            const PlannerConfig& config, std::uint64_t seed);

/// The dense path on exactly the states the motion checks visit: each segment split into the
/// fewest equal steps with no joint moving more than step_rad and no L2 step above max_l2_rad.
/// @return waypoints.front() first, every waypoint exactly, empty for an empty path.
std::vector<VectorX> densifyPath(const std::vector<VectorX>& waypoints, double step_rad, double max_l2_rad);

/// The final check of a dense path (defensive: by construction its states passed a motion check).
/// @return nullopt when every state is valid, else the first invalid one, described.
std::optional<std::string> firstInvalidState(const CollisionChecker& checker, const std::vector<VectorX>& states);

}  // namespace nbv::planning

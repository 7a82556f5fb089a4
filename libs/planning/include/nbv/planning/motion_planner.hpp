#pragma once
// Joint-space motion planning with OMPL's RRT-Connect against the occupancy map (the "planning"
// box of the paper's Fig. 1: the arm moves to the chosen view). OMPL stays in the .cpp.

#include <cstdint>
#include <string>
#include <vector>

#include "nbv/core/types.hpp"
#include "nbv/core/yaml.hpp"
#include "nbv/map/occupancy_map.hpp"
#include "nbv/planning/collision_checker.hpp"
#include "nbv/robot/robot_model.hpp"

namespace nbv::planning {

/// Planner parameters (YAML section `planning:`; the CollisionConfig keys sit in the same section).
struct PlannerConfig {
  double time_limit_s = 3.0;           ///< wall-clock limit of RRT-Connect per plan
  double range_rad = 0;                ///< RRT-Connect range (L2 in joint space); 0 = OMPL default (0.2 x extent)
  /// OMPL motion-check resolution as a fraction of the joint space's extent (L2 diagonal).
  double validity_resolution = 0.005;
  /// The final path is interpolated so that no joint moves more than this between two states,
  /// and every one of those states is checked.
  double interpolation_step_rad = 0.02;
  bool simplify = true;                ///< deterministic shortcutting (PathSimplifier::simplifyMax)
  CollisionConfig collision;

  void validate(const std::string& where) const;
};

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
  bool ok() const { return status == PlanStatus::Success; }
};

/// RRT-Connect in the arm's joint space (RealVectorStateSpace bounded by the joint limits) with
/// CollisionChecker as OMPL's state validity checker. Same map, start, goal and seed give the same
/// path, within a process and across processes, unless the time limit interferes (see
/// docs/PLANNING.md). Thread safety: plan() is const and may run concurrently. The robot model
/// must outlive the planner.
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

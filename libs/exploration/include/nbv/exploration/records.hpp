#pragma once
// What the loop records per iteration: enough to reproduce the paper's Table 1 figures and to
// draw its Figs. 5-8 (see docs/RUN_OUTPUT.md for the file format).

#include <optional>
#include <string>
#include <vector>

#include "nbv/evaluation/view_evaluator.hpp"
#include "nbv/map/clusters.hpp"
#include "nbv/planning/motion_planner.hpp"
#include "nbv/views/view_sampler.hpp"

namespace nbv::exploration {

/// Frames asked for in a row before a camera that gives none ends the run (SensorFailure).
constexpr int kSenseAttempts = 3;
/// Moves in a row that the arm may stop short of before the run ends (ArmFailure).
constexpr int kArmFaultLimit = 2;

enum class StopReason {
  None,                 ///< still running
  ScoreBelowThreshold,  ///< best score under the threshold; that pose was still visited
  MaxIterations,
  NoCandidates,         ///< no reachable, plausible candidate
  NoUnknownVoxels,
  AllPlansFailed,       ///< every candidate tried failed to plan
  NoProgress,           ///< the last iterations revealed (almost) nothing (StopConfig::stall_*)
  SensorFailure,        ///< the camera gave no frame, kSenseAttempts times in a row
  ArmFailure,           ///< the arm stopped short of its goal kArmFaultLimit times in a row
  Interrupted,          ///< Explorer::requestStop (SIGINT/SIGTERM, a preempted action)
  Error,
};
const char* toString(StopReason r);
/// True for the reasons that mean the world failed the run (error, sensor or arm failure), as
/// opposed to a decision of the loop or an interruption: summary status "failed", exit code 1.
bool isFailure(StopReason r);

/// One evaluated candidate view.
struct CandidateRecord {
  views::Candidate candidate;
  std::size_t n_first = 0, n_posterior = 0;
  double score = 0;
  /// The evaluator's metric value (ViewEvaluation::metric); empty for evaluators that only count.
  std::optional<double> metric;
  /// What the candidates are ranked by: score x scoring::travelDiscount (= score without travel
  /// cost), or the metric or a random draw (scoring::Ranking, rankCandidates).
  double utility = 0;
  double travel_m = 0;  ///< straight line from the camera position at the iteration's start
  planning::PlanStatus plan_status = planning::PlanStatus::NotTried;  ///< the planner's status for the attempts made
};

/// One iteration of the loop of the paper's Fig. 1.
struct IterationRecord {
  int iteration = 0;
  std::vector<map::Cluster> clusters;
  std::vector<CandidateRecord> candidates;   ///< in sampling order
  views::SamplingStats sampling;
  std::optional<std::size_t> chosen;         ///< index into candidates
  /// Best score among the candidates (all of them valid goals): the stop rule's value.
  double best_score = 0;
  std::vector<map::VoxelIndex> expected_voxels;  ///< of the chosen view
  /// Expected voxels of the visited view still unknown after the move (VisibilityWeights misses).
  std::size_t missed_voxels = 0;
  /// Expected voxels of the visited view known after the move (the calibrated stop's precision).
  std::size_t expected_realized = 0;
  std::vector<map::VoxelIndex> realized_voxels;  ///< unknown before the move, known after
  std::vector<VectorX> joint_path;           ///< executed, interpolated
  std::vector<Vec3> camera_path;             ///< camera optical centre along joint_path
  std::vector<Isometry3> sensing_poses;      ///< frames integrated during the move
  /// Points the self-filter (sensor.self_filter) removed from those frames: points on the arm's
  /// padded collision shapes at each frame's joint state. 0 when the filter is off.
  std::size_t self_filtered_points = 0;
  int plan_attempts = 0, plan_failures = 0;
  /// States of the executed path spent leaving the way the arm came, because its configuration
  /// at the start of the iteration was invalid in the new map (0: none; Explorer planBest).
  std::size_t retreat_states = 0;
  /// A fault of the world met in this iteration and what the loop did about it, e.g. "arm stopped
  /// at waypoint 12 of 40: ...; replanning from there"; empty when none.
  std::string fault;
  /// After the move: the largest joint difference between the configuration the arm reports and
  /// the path's last waypoint (radians). The next iteration plans from the reported one.
  double arm_deviation_rad = 0;
  /// True when the chosen view was visited (the move ran); false for an iteration that ended in
  /// a stop decision before moving (StopConfig::visit_final_view = false) or in a failure.
  bool visited = false;
  /// Table 1's distance (paper 4.3): straight line between the camera optical centre of the
  /// previous visited view (the start pose for the first) and this one's; 0 when not visited.
  double pose_distance_m = 0;
  /// What the camera's optical centre travelled along the executed, interpolated path.
  double camera_path_m = 0;
  double joint_distance_rad = 0, camera_rotation_rad = 0;
  /// Wall time per stage. move_ms is the arm's motion alone: the frames taken on the way count in
  /// capture_ms (CameraInterface::capture, the simulator's rendering) and integrate_ms (the map).
  double sample_ms = 0, eval_ms = 0, plan_ms = 0, move_ms = 0, integrate_ms = 0;
  double capture_ms = 0;
  map::VolumeStats stats_after;
};

/// Totals of a run.
struct RunSummary {
  int iterations = 0;  ///< loop iterations (records emitted), including a final one with no move
  int views = 0;       ///< views visited (Table 1's "iterations": the poses the arm moved to)
  StopReason stop_reason = StopReason::None;
  std::string error;
  /// Best score among the valid candidates of the last iteration (the stop rule's value).
  double final_best_score = 0;
  double pose_distance_m = 0;  ///< sum of IterationRecord::pose_distance_m (Table 1's distance)
  double camera_path_m = 0;    ///< sum of IterationRecord::camera_path_m
  double joint_distance_rad = 0, camera_rotation_rad = 0;
  int planning_failures = 0;
  double total_time_s = 0;
  map::VolumeStats final_stats;
};

}  // namespace nbv::exploration

#pragma once
// What the loop records per iteration: enough to reproduce the paper's Table 1 figures and to
// draw its Figs. 5-8 (see docs/RUN_OUTPUT.md for the file format).

#include <optional>
#include <string>
#include <vector>

#include "nbv/evaluation/view_evaluator.hpp"
#include "nbv/map/clusters.hpp"
#include "nbv/views/view_sampler.hpp"

namespace nbv::exploration {

enum class StopReason {
  None,                 ///< still running
  ScoreBelowThreshold,  ///< best score under the threshold; that pose was still visited
  MaxIterations,
  NoCandidates,         ///< no reachable, plausible candidate
  NoUnknownVoxels,
  AllPlansFailed,       ///< every candidate tried failed to plan
  NoProgress,           ///< the last iterations revealed (almost) nothing (StopConfig::stall_*)
  Error,
};
const char* toString(StopReason r);

/// One evaluated candidate view.
struct CandidateRecord {
  views::Candidate candidate;
  std::size_t n_first = 0, n_posterior = 0;
  double score = 0;
  /// "not_tried", "goal_in_collision", or the planner's status for the attempts made.
  std::string plan_status = "not_tried";
};

/// One iteration of the loop of the paper's Fig. 1.
struct IterationRecord {
  int iteration = 0;
  std::vector<map::Cluster> clusters;
  std::vector<CandidateRecord> candidates;   ///< in sampling order
  views::SamplingStats sampling;
  std::optional<std::size_t> chosen;         ///< index into candidates
  double best_score = 0;
  std::vector<map::VoxelIndex> expected_voxels;  ///< of the chosen view
  std::vector<map::VoxelIndex> realized_voxels;  ///< unknown before the move, known after
  std::vector<VectorX> joint_path;           ///< executed, interpolated
  std::vector<Vec3> camera_path;             ///< camera optical centre along joint_path
  std::vector<Isometry3> sensing_poses;      ///< frames integrated during the move
  int plan_attempts = 0, plan_failures = 0;
  std::size_t goals_in_collision = 0;        ///< candidates whose goal configuration is not valid
  double camera_distance_m = 0, joint_distance_rad = 0, camera_rotation_rad = 0;
  double sample_ms = 0, eval_ms = 0, plan_ms = 0, move_ms = 0, integrate_ms = 0;
  map::VolumeStats stats_after;
};

/// Totals of a run.
struct RunSummary {
  int iterations = 0;
  StopReason stop_reason = StopReason::None;
  std::string error;
  double camera_distance_m = 0, joint_distance_rad = 0, camera_rotation_rad = 0;
  int planning_failures = 0;
  double total_time_s = 0;
  map::VolumeStats final_stats;
};

}  // namespace nbv::exploration

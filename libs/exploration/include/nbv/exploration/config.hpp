#pragma once
// Every parameter of an exploration run, one plain struct per component (DESIGN.md example 2).
// The documented defaults are the initialisers here and in each component's config; the example
// file configs/default.yaml lists them all.

#include <cstdint>
#include <string>

#include "nbv/evaluation/view_evaluator.hpp"
#include "nbv/map/occupancy_map.hpp"
#include "nbv/planning/motion_planner.hpp"
#include "nbv/scoring/score.hpp"
#include "nbv/scoring/visibility.hpp"
#include "nbv/sensor/camera.hpp"
#include "nbv/views/view_sampler.hpp"

namespace nbv::exploration {

/// When the loop stops (paper 3.6 and Fig. 1).
struct StopConfig {
  /// Stop after visiting a best pose whose Eq. 2 score is below this (paper: 0.1%).
  double score_threshold = 0.001;
  int max_iterations = 30;
  /// Candidates tried in score order when planning to the best fails (paper Fig. 1).
  int max_plan_attempts = 8;
  /// Beyond the paper: stop ("no_progress") when the last `stall_iterations` iterations together
  /// revealed less than `stall_fraction` of the exploration volume. Eq. 2 counts every unknown
  /// voxel a ray can reach, also where the sensor will return nothing (open space with no surface
  /// behind it within range), so a view can keep its score while revealing nothing; the paper
  /// itself lists lack of progress as a common termination criterion (sec. 1). 0 disables.
  int stall_iterations = 3;
  double stall_fraction = 0.001;
  /// Paper 3.6: the best pose is "still visited since it was evaluated but will be the last"
  /// when its score is under the threshold (true, configs/paper.yaml). Beyond the paper (false,
  /// the default): a view predicted to reveal less than the threshold is not worth the motion, so
  /// the loop stops without moving there.
  bool visit_final_view = false;
};

/// Sensing while the arm moves (paper 4.1): a frame whenever the camera has moved this far or
/// turned this much since the last frame, and always at the goal.
struct SensingConfig {
  double step_distance_m = 0.10;
  double step_angle_deg = 10.0;
  bool sense_while_moving = true;
};

/// The whole loop's configuration.
struct ExplorationConfig {
  std::uint64_t seed = 1;
  map::MapConfig map;
  sensor::CameraIntrinsics camera = sensor::CameraIntrinsics::defaults();
  views::SamplingConfig sampling;
  evaluation::EvaluationConfig evaluation;
  scoring::ScoringConfig scoring;
  planning::PlannerConfig planning;
  StopConfig stop;
  SensingConfig sensing;
  scoring::VisibilityLearningConfig learning;
};

/// Reads the `stop:` and `sensing:` sections (InputError naming the key on bad values).
StopConfig loadStopConfig(const YamlReader& section);
SensingConfig loadSensingConfig(const YamlReader& section);

}  // namespace nbv::exploration

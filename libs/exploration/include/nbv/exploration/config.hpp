#pragma once
// Every parameter of an exploration run, one plain struct per component (DESIGN.md example 2).
// The documented defaults are the initialisers here and in each component's config; the example
// file configs/default.yaml lists them all.

#include <cstdint>
#include <string>

#include "nbv/evaluation/metrics.hpp"
#include "nbv/evaluation/view_evaluator.hpp"
#include "nbv/map/occupancy_map.hpp"
#include "nbv/planning/motion_planner.hpp"
#include "nbv/scoring/score.hpp"
#include "nbv/scoring/visibility.hpp"
#include "nbv/sensor/camera.hpp"
#include "nbv/sensor/sensor_config.hpp"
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
  /// Beyond the paper: the calibrated stop. 0 (the paper): the threshold is compared with the best
  /// Eq. 2 score, the gain the view *predicts*. k > 0: with the gain it is expected to *realise*:
  /// best score x p, p = min(1, sum of expected voxels that became known / sum of expected voxels)
  /// over the last k visited views (the run's measured precision; p = 1 before any view). The
  /// threshold keeps Eq. 2's meaning (a fraction of the unknown volume); only the prediction is
  /// corrected by how well this run's predictions came true. The tail views of a run predict
  /// voxels no reachable view can see (inside hollow obstacles, behind surfaces) and realise a few
  /// percent of them, so an uncalibrated score stays over the threshold for views that reveal
  /// almost nothing.
  /// Default 0, as the paper; 2 is measured (ablation calibrated_stop, docs/EXPLORATION.md): with
  /// 600 candidates and the no-return space it stops open_cell seed 1 at 97.96 %, so it is not the
  /// default.
  int calibrated_views = 0;

  /// Throws InputError "<where>: <key>: ..." for the first value its declaration rejects.
  void validate(const std::string& where) const;
};

/// The `stop:` section, one line per field (nbv/core/config.hpp).
template <class V>
void declare(V& v, StopConfig& c) {
  using config::Check;
  v("score_threshold", c.score_threshold, "stop after a best view whose Eq. 2 score is below this (paper: 0.1%)",
    Check::range(0, 1));
  v("max_iterations", c.max_iterations, "iterations at most (at most 10000)", Check::range(1, 10000));
  v("max_plan_attempts", c.max_plan_attempts,
    "candidates tried in score order when planning fails (paper Fig. 1; at most 10000)", Check::range(1, 10000));
  v("stall_iterations", c.stall_iterations,
    "stop (no_progress) when this many iterations together revealed less than stall_fraction; 0 disables",
    Check::atLeast(0));
  v("stall_fraction", c.stall_fraction, "fraction of the exploration volume, see stall_iterations",
    Check::range(0, 1));
  v("visit_final_view", c.visit_final_view, "still visit the best view under the threshold (paper 3.6)");
  v("calibrated_views", c.calibrated_views,
    "compare the threshold with best score x the measured precision of the last this many views; 0 = the score "
    "(paper)",
    Check::atLeast(0));
}
/// Errors in a file name the key path ("stop.max_iterations").
constexpr config::ErrorStyle errorStyle(const StopConfig*) { return config::ErrorStyle::KeyPath; }

/// Sensing while the arm moves (paper 4.1): a frame whenever the camera has moved this far or
/// turned this much since the last frame, and always at the goal.
struct SensingConfig {
  double step_distance_m = 0.10;
  double step_angle_deg = 10.0;
  bool sense_while_moving = true;

  /// Throws InputError "<where>: <key>: ..." for the first value its declaration rejects.
  void validate(const std::string& where) const;
};

/// The `sensing:` section, one line per field (nbv/core/config.hpp).
template <class V>
void declare(V& v, SensingConfig& c) {
  using config::Check;
  v("step_distance_m", c.step_distance_m, "a frame every this many metres of camera travel", Check::above(0));
  v("step_angle_deg", c.step_angle_deg, "...or this many degrees of camera rotation", Check::above(0));
  v("sense_while_moving", c.sense_while_moving, "integrate frames along the path, not only at the goal (paper 4.1)");
}
/// Errors in a file name the key path ("sensing.step_distance_m").
constexpr config::ErrorStyle errorStyle(const SensingConfig*) { return config::ErrorStyle::KeyPath; }

/// The whole loop's configuration.
struct ExplorationConfig {
  std::uint64_t seed = 1;
  map::MapConfig map;
  sensor::CameraIntrinsics camera = sensor::CameraIntrinsics::defaults();
  sensor::SensorConfig sensor;  ///< no-return pixels and the self-filter (section `sensor:`)
  views::SamplingConfig sampling;
  evaluation::EvaluationConfig evaluation;
  scoring::ScoringConfig scoring;
  planning::PlannerConfig planning;
  StopConfig stop;
  SensingConfig sensing;
  scoring::VisibilityLearningConfig learning;

  /// Every section's validation; errors read "<where>: <section>: <key>: ...".
  void validate(const std::string& where) const;
  /// Whether the camera should report its no-return pixels (PointCloud::no_return_W): the map
  /// clears along them (sensor.no_return: clear_to_max_range), or the learning reads them
  /// (learning.no_return). Under sensor.no_return: ignore the loop takes them out of the cloud
  /// before the map sees it, so the map is the same as without them.
  bool reportsNoReturn() const {
    return sensor.clearsNoReturn() || (learning.enabled && (learning.no_return || learning.no_return_space));
  }
  /// Whether evaluations predict which rays return (learning.no_return_space): only where the
  /// map does not clear along no-return rays, since there every ray's voxels are revealed.
  bool predictsReturns() const { return learning.enabled && learning.no_return_space && !sensor.clearsNoReturn(); }
};

/// The engine's top level of a run config file: the seed, then one section per component, in
/// file order (nbv/io/engine_config.hpp reads and writes it).
template <class V>
void declare(V& v, ExplorationConfig& c) {
  v("seed", c.seed, "seed of every random draw of the run (sampling, planning, sensor noise)");
  v.section("map", c.map);
  v.section("camera", c.camera, sensor::loadIntrinsics);  // also accepts the fov form
  v.section("sensor", c.sensor);
  v.section("sampling", c.sampling);
  v.section("evaluation", c.evaluation);
  v.section("scoring", c.scoring);
  v.section("planning", c.planning);
  v.section("stop", c.stop);
  v.section("sensing", c.sensing);
  v.section("learning", c.learning);
  // Across sections: ranking by the metric needs an evaluation that has one.
  const scoring::ScoringEntry* ranking = scoring::scoringTypes().find(c.scoring.type);
  v.rule("scoring.type", !ranking || ranking->ranking != scoring::Ranking::Metric || evaluation::hasMetric(c.evaluation.type),
         c.scoring.type + " ranks by the evaluation's metric, and evaluation.type '" + c.evaluation.type +
             "' has none (use " + evaluation::metricTypesText() + ")");
}

/// Reads the `stop:` and `sensing:` sections (InputError naming the key on bad values).
StopConfig loadStopConfig(const YamlReader& section);
SensingConfig loadSensingConfig(const YamlReader& section);

}  // namespace nbv::exploration

#pragma once
// What the loop records per iteration: enough to reproduce the paper's Table 1 figures and to
// draw its Figs. 5-8 (see docs/RUN_OUTPUT.md for the file format).
//
// Each struct is declared once, next to it, in the style of the config (nbv/core/config.hpp):
//
//   template <class V> void declare(V& v, const CandidateRecord& c) {
//     v("score", c.score, kIterationFile, "Eq. 2's score");
//   }
//
// lists every field once with its file key, the files it goes to (RecordSink) and a doc string.
// The run files (io::RunWriter, io::saveCheckpoint) are written, and read back, by visiting the
// declaration, and docs/RUN_OUTPUT.md's field tables are generated from it: adding a field to a
// file is one line here. A visitor V provides
//   operator()(key, value, sinks, doc)      a value: a field, or a figure computed from the struct
//   pose(T_W_C, sinks, doc)                 a pose written as "position" and "quaternion"
//   object(key, sinks, doc, fill)           a sub-object; fill(sub_visitor) declares its fields
// and writes or reads a value only when `sinks` has the file it serves.

#include <optional>
#include <string>
#include <type_traits>
#include <utility>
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

/// The files a declared field goes to (a bit mask; docs/RUN_OUTPUT.md describes each file).
enum RecordSink : unsigned {
  kIterationFile = 1u << 0,     ///< iterations/iter_NNN.json
  kIterationRow = 1u << 1,      ///< iterations.csv's columns and summary.json's per_iteration rows
  kLoopCheckpoint = 1u << 2,    ///< checkpoint/state.json "loop" (LoopState, read back by --resume)
  kWriterCheckpoint = 1u << 3,  ///< checkpoint/state.json "writer" (the writer's totals) and summary.json
  kSummary = 1u << 4,           ///< summary.json after every iteration and at the end
  kSummaryEnd = 1u << 5,        ///< summary.json once the run has finished
  /// Modifier: an empty optional leaves the key out instead of writing null (and a reader accepts
  /// its absence: files written before the field existed).
  kOmitEmpty = 1u << 8,
  /// Modifier of a kLoopCheckpoint field that grows with the map (the learnt misses): it goes to
  /// the checkpoint's binary files (nbv-checkpoint/2: checkpoint/*.nbvc, what changed since the
  /// last one), not to state.json.
  kCheckpointBinary = 1u << 9,
};

/// The return type of a declaration that serves both `T` (readers) and `const T` (writers).
template <class S, class T>
using DeclarationOf = std::enable_if_t<std::is_same_v<std::remove_const_t<S>, T>>;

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
  ChooserStopped,       ///< the ranking hook's chooser ended the run (StopExploring: a person's Stop)
  Error,
};
const char* toString(StopReason r);
/// True for the reasons that mean the world failed the run (error, sensor or arm failure), as
/// opposed to a decision of the loop or an interruption: summary status "failed", exit code 1.
bool isFailure(StopReason r);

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

/// RunSummary's fields. `S` is RunSummary or const RunSummary (a reader fills the fields of its
/// file; figures computed from final_stats are written only).
template <class V, class S>
DeclarationOf<S, RunSummary> declare(V& v, S& s) {
  constexpr unsigned L = kLoopCheckpoint, W = kWriterCheckpoint, A = kSummary, E = kSummaryEnd;
  v("iterations", s.iterations, L | A, "loop iterations (records emitted), including a final one with no move");
  v("views", s.views, L | W | A, "views visited: Table 1's \"iterations\", the poses the arm moved to");
  v("stop_reason", s.stop_reason, E, "why the loop stopped (StopReason)");
  v("error", s.error, E, "the failure's message; null when none");
  v("final_best_score", s.final_best_score, L | A, "best score of the last iteration (the stop rule's value)");
  v("pose_distance_m", s.pose_distance_m, L | W | A, "Table 1's distance: sum of the iterations' pose_distance_m");
  v("camera_path_m", s.camera_path_m, L | W | A, "sum of the iterations' camera_path_m");
  v("joint_distance_rad", s.joint_distance_rad, L | W | A, "sum of the iterations' joint_distance_rad");
  v("camera_rotation_rad", s.camera_rotation_rad, L | W | A, "sum of the iterations' camera rotation");
  v("planning_failures", s.planning_failures, L | A, "sum of the iterations' plan_failures");
  v("total_time_s", s.total_time_s, L | E, "wall time of the run, over all its sessions (timing)");
  v("known_fraction", s.final_stats.knownFraction(), E, "known fraction of the exploration volume (after each iteration: the last row's)");
  v("known_volume_m3", s.final_stats.knownVolume(), E, "known volume at the end");
  v("unknown_volume_m3", s.final_stats.unknownVolume(), E, "unknown volume at the end");
}

/// Who chose a run's views when not the engine's ranking: a person at `nbv human` (docs/HUMAN.md).
/// A camera pose a chooser placed (Choice::placed) at one iteration, as it was given: the numbers
/// the pose is made from (poseOf), so that a run visiting it again builds the same pose bit for bit.
struct PlacedView {
  int iteration = 0;
  double position[3] = {0, 0, 0};
  double quaternion[4] = {1, 0, 0, 0};  ///< w, x, y, z; normalised by poseOf
};

template <class V, class S>
DeclarationOf<S, PlacedView> declare(V& v, S& s) {
  constexpr unsigned A = kSummary;
  v("iteration", s.iteration, A, "the iteration it was chosen in");
  v("position", s.position, A, "camera optical centre in the world, m");
  v("quaternion", s.quaternion, A, "camera orientation (optical frame), w x y z");
}

/// The camera pose of a placed view; InputError naming `where` for a zero or non-finite quaternion
/// or a non-finite position.
Isometry3 poseOf(const PlacedView& v, const std::string& where);

/// io::RunWriter::setChooser writes it to summary.json; an autonomous run has none of its keys.
struct ChooserRecord {
  /// The words of `choices`, written here only.
  static constexpr const char* kPick = "pick";    ///< one of the iteration's sampled candidates
  static constexpr const char* kPlace = "place";  ///< a view the person placed (Choice::placed)
  std::string explorer;               ///< "human"
  std::string condition;              ///< "blind" (scores hidden) or "assisted" (scores shown)
  /// One per iteration from 0 the person chose in: from the page showing its candidates to the choice.
  std::vector<double> think_time_s;
  double think_time_total_s = 0;      ///< their sum: the part of total_time_s the person spent thinking
  std::vector<std::string> choices;   ///< one per think_time_s: kPick or kPlace
  std::vector<PlacedView> placed_views;  ///< the placed views, in order (`nbv explore --place` visits them again)
};

template <class V, class S>
DeclarationOf<S, ChooserRecord> declare(V& v, S& s) {
  // kOmitEmpty: a reader of the placed views (nbv explore --place) takes a file with only those.
  constexpr unsigned A = kSummary | kOmitEmpty;
  v("explorer", s.explorer, A, "who chose the views: human (nbv human); absent for the engine's own ranking");
  v("condition", s.condition, A, "blind (candidates without scores) or assisted (with their scores)");
  v("think_time_s", s.think_time_s, A, "per iteration from 0 (the person's choices): seconds from the page showing the candidates to the choice");
  v("think_time_total_s", s.think_time_total_s, A, "sum of think_time_s, part of total_time_s");
  v("choices", s.choices, A, "per choice, as think_time_s: pick (a sampled candidate) or place (a view the person placed)");
  v("placed_views", s.placed_views, A,
    "the placed views: {iteration, position, quaternion (w, x, y, z)} as the page sent them; nbv explore --place visits them again");
}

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

template <class V>
void declare(V& v, const CandidateRecord& c) {
  constexpr unsigned F = kIterationFile;
  v.pose(c.candidate.T_W_C, F, "the candidate's camera pose (optical frame in the world)");
  v("cluster", c.candidate.cluster, F, "index of the cluster it was aimed at (paper 3.3); -1: a view the chooser placed");
  v("score", c.score, F, "Eq. 2's score");
  v("n_first", c.n_first, F, "unknown voxels the view would see first (Algorithm 1)");
  v("n_posterior", c.n_posterior, F, "unknown voxels behind those (Algorithm 1)");
  v("joints", c.candidate.joints, F, "the IK solution it was sampled with (rad)");
  v("metric", c.metric, F | kOmitEmpty, "the evaluator's metric value; only for metric evaluations");
  v("utility", c.utility, F, "what the candidates are ranked by");
  v("travel_m", c.travel_m, F, "straight line from the camera position at the iteration's start");
  v("plan_status", c.plan_status, F, "not_tried, goal_in_collision or the planner's status");
}

/// One iteration of the loop of the paper's Fig. 1.
struct IterationRecord {
  int iteration = 0;
  std::vector<map::Cluster> clusters;
  /// In sampling order; a view the chooser placed (Choice::placed, cluster -1) last.
  std::vector<CandidateRecord> candidates;
  /// The sampled candidates' count: a placed view is not one.
  std::size_t sampledCandidates() const {
    std::size_t n = 0;
    for (const CandidateRecord& c : candidates) n += c.candidate.cluster >= 0 ? 1 : 0;
    return n;
  }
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
  /// Voxels those frames' no-return pixels taught a miss (learning.no_return; VisibilityWeights).
  std::size_t no_return_missed_voxels = 0;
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
  /// Wall time of Explorer::run's between_iterations just before this iteration: the front
  /// end's work between two iterations (SimulatedRun's checkpoint of the previous one).
  double between_ms = 0;
  /// evaluation.coarse_check only: whether the coarse-to-fine evaluation ranked first the view
  /// the exact evaluation of every candidate ranks first.
  std::optional<bool> coarse_agreed;
  /// Candidates evaluated on the map itself; the others' counts and score are estimates on the
  /// coarse map (evaluation.coarse_factor; all of them when it is 1).
  std::size_t exact_candidates = 0;
  map::VolumeStats stats_after;
  /// The run's totals after this iteration (accumulate): the writer's cumulative figures.
  RunSummary totals;
};

/// What the run's judges say of an iteration beside the loop (io::RunWriter: the prediction
/// scored against what the move revealed, the simulator's coverage oracle); nullopt where unknown.
struct IterationJudgement {
  std::optional<double> precision, recall, observable_known_fraction;
};

/// IterationRecord's fields, with the judgement's. The iterations.csv columns (kIterationRow) are
/// in this order: new ones go last, so that readers that count columns keep working. `R` and `J`
/// are const for writers; readers (io::FieldReader) fill the fields of their file.
template <class V, class R, class J>
std::enable_if_t<std::is_same_v<std::remove_const_t<R>, IterationRecord> &&
                 std::is_same_v<std::remove_const_t<J>, IterationJudgement>>
declare(V& v, R& r, J& j) {
  constexpr unsigned F = kIterationFile, C = kIterationRow;
  v("iteration", r.iteration, F | C, "the loop's iteration, from 0");
  v("visited", r.visited, F | C, "the chosen view was visited (the move ran); 1/0 in the CSV");
  v("best_score", r.best_score, F | C, "best score among the candidates: the stop rule's value");
  v("n_candidates", r.sampling.attempts, C, "poses drawn");
  v("n_reachable", r.candidates.size(), C, "poses kept: IK reached them and they see unknown space");
  v("predicted_voxels", r.expected_voxels.size(), C, "voxels the chosen view was expected to reveal");
  v("realized_voxels", r.realized_voxels.size(), C, "voxels unknown before the move and known after");
  v("precision", j.precision, C, "share of the expected voxels realised; visited views only");
  v("recall", j.recall, C, "share of the realised voxels expected; visited views only");
  v("known_fraction", r.stats_after.knownFraction(), C, "known fraction of the exploration volume after");
  v("observable_known_fraction", j.observable_known_fraction, C, "the coverage oracle's figure (simulator)");
  v("pose_distance_m", r.totals.pose_distance_m, C, "Table 1's distance so far (run total)");
  v("camera_path_m", r.totals.camera_path_m, C, "camera path so far (run total)");
  v("joint_distance_rad", r.totals.joint_distance_rad, C, "joint distance so far (run total)");
  v("sample_ms", r.sample_ms, C, "wall time of sampling (timing)");
  v("eval_ms", r.eval_ms, C, "wall time of the evaluation (timing)");
  v("plan_ms", r.plan_ms, C, "wall time of planning (timing)");
  v("move_ms", r.move_ms, C, "wall time of the arm's motion alone (timing)");
  v("integrate_ms", r.integrate_ms, C, "wall time of the map updates (timing)");
  v("plan_attempts", r.plan_attempts, C, "candidates planned to");
  v("plan_failures", r.plan_failures, C, "of those, plans that failed");
  v("goals_in_collision", r.sampling.goal_in_collision, C, "reachable poses whose IK solutions all collide");
  v("frames_integrated", r.sensing_poses.size(), C, "frames integrated during the move");
  v("capture_ms", r.capture_ms, C, "wall time of the camera's captures (timing)");
  v("self_filtered_points", r.self_filtered_points, F | C, "points the self-filter removed");
  v("clusters", r.clusters, F, "unknown-space clusters (paper 3.2): id, size, centroid, volume_m3");
  v("candidates", r.candidates, F, "the evaluated candidates in sampling order (CandidateRecord)");
  v("chosen", r.chosen, F, "index of the chosen candidate; null when none");
  v("pose_distance_m", r.pose_distance_m, F, "Table 1's distance of this view (0 when not visited)");
  v("camera_path_m", r.camera_path_m, F, "camera path of this move");
  v("joint_distance_rad", r.joint_distance_rad, F, "joint distance of this move");
  v.object("sampling", F, "why sampled poses were dropped (SamplingStats)", [&](auto& s) {
    s("attempts", r.sampling.attempts, F, "poses drawn");
    s("unreachable", r.sampling.unreachable, F, "no IK solution");
    s("implausible", r.sampling.implausible, F, "looking at no unknown space");
    s("out_of_hemisphere", r.sampling.out_of_hemisphere, F, "outside the sampling hemisphere");
    s("too_close", r.sampling.too_close, F, "closer than the minimum distance");
    s("too_low", r.sampling.too_low, F, "below the minimum height");
    s("goal_in_collision", r.sampling.goal_in_collision, F, "every IK solution collides");
    s("kept", r.sampledCandidates(), F, "candidates kept (a placed view is not one)");
  });
  v("missed_voxels", r.missed_voxels, F, "expected voxels still unknown after the move");
  v("no_return_missed_voxels", r.no_return_missed_voxels, F | C,
    "unknown voxels the move's no-return pixels crossed, each learnt as missed from that direction");
  v("between_ms", r.between_ms, C,
    "wall time of the front end's work before this iteration (Explorer::run's between_iterations: the checkpoint) (timing)");
  v("coarse_agreed", r.coarse_agreed, F | C | kOmitEmpty,
    "evaluation.coarse_check: the coarse-to-fine evaluation ranked first the exact evaluation's first view");
  v("exact_candidates", r.exact_candidates, F,
    "candidates evaluated on the map itself; the others' counts and score are coarse estimates (evaluation.coarse_factor)");
  v("retreat_states", r.retreat_states, F, "path states spent leaving the way the arm came");
  v("fault", r.fault, F, "a fault of the world and what the loop did; null when none");
  v("arm_deviation_rad", r.arm_deviation_rad, F, "largest joint difference of the reported end configuration");
  v("expected_voxels", r.expected_voxels, F, "the chosen view's expected voxels (sorted linear indices)");
  v("realized_voxels", r.realized_voxels, F, "voxels unknown before the move, known after (linear indices)");
  v("joint_path", r.joint_path, F, "executed joint path, interpolated (rad)");
  v("camera_path", r.camera_path, F, "camera optical centre along joint_path");
  v("sensing_poses", r.sensing_poses, F, "camera poses of the frames integrated during the move");
  v("expected_realized", r.expected_realized, 0, "expected voxels known after the move (in memory only)");
  v("camera_rotation_rad", r.camera_rotation_rad, 0, "camera rotation of this move (summed in the totals)");
#ifdef NBV_TEST_EXTRA_RECORD_FIELD
  // A test build's extra field (tests/unit/io test_record_field): one line reaches every output.
  v("test_extra", r.iteration * 10 + 7, F | C, "test builds only");
#endif
}

/// IterationRecord's fields without a judgement (the iteration file has none).
template <class V>
void declare(V& v, const IterationRecord& r) {
  const IterationJudgement none;
  declare(v, r, none);
}

/// Adds one iteration to the run's totals: the only place they are summed.
inline void accumulate(RunSummary& s, const IterationRecord& r) {
  ++s.iterations;
  s.views += r.visited ? 1 : 0;
  s.final_best_score = r.best_score;
  s.pose_distance_m += r.pose_distance_m;
  s.camera_path_m += r.camera_path_m;
  s.joint_distance_rad += r.joint_distance_rad;
  s.camera_rotation_rad += r.camera_rotation_rad;
  s.planning_failures += r.plan_failures;
}


}  // namespace nbv::exploration

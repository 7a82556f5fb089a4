#pragma once
// The decisions of the loop of Fig. 1 as small units that Explorer composes and that tests and
// other front ends (a ROS action, a strategy comparison) can run alone. Each takes its inputs
// explicitly and writes its outputs into the IterationRecord; none touches the camera, the arm or
// the map's contents, so each is deterministic given its arguments.
//
//   snapshot -> map::UnknownSet::of, once per iteration, read by the three stages below
//   sample   -> map::clusterUnknown, views::sampleViews (paper 3.3, Eq. 1) with a GoalCheck
//   evaluate -> ViewEvaluator::evaluate per candidate in parallel on one EvaluationContext
//               (paper 3.5, Algorithm 1)
//   rank     -> rankCandidates (paper 3.6, Eq. 2)                    [here]
//   plan     -> planning::MotionPlanner (set-up, solve, post-process), from retreatStart() when needed [here]
//   move     -> ArmInterface::followPath, measured by PathMeter       [here]
//   sense    -> SensingSchedule decides when a frame is due          [here]
//   decide   -> StopRule, every stop rule and the one place they live [here]

#include <cstddef>
#include <functional>
#include <utility>
#include <vector>

#include "nbv/core/rng.hpp"
#include "nbv/core/types.hpp"
#include "nbv/evaluation/view_evaluator.hpp"
#include "nbv/exploration/config.hpp"
#include "nbv/exploration/records.hpp"
#include "nbv/map/clusters.hpp"
#include "nbv/scoring/score.hpp"
#include "nbv/scoring/visibility.hpp"
#include "nbv/views/view_sampler.hpp"

namespace nbv::exploration {

/// What ranking needs besides the candidates and their evaluations.
struct RankInputs {
  const scoring::Scorer& scorer;
  const scoring::VisibilityWeights& visibility;
  map::InnerOuterVolume inner_outer;  ///< Eq. 2's denominator, fixed for the run (paper 3.6)
  double resolution_m = 0;
  Vec3 camera_now_W = Vec3::Zero();   ///< camera position at the iteration's start (travel)
  double travel_cost_per_m = 0;       ///< ScoringConfig::travel_cost_per_m
  scoring::Ranking ranking = scoring::Ranking::Score;  ///< scoring::rankingOf(ScoringConfig)
  /// Ranking::Random only: seed of this ranking's draws (the loop forks it per iteration).
  std::uint64_t random_seed = 0;
  /// ScoringConfig::tour_size and tour_min_ratio: 1 = the single best first (the paper).
  int tour_size = 1;
  double tour_min_ratio = 0.5;
};

/// The order of a shortest open tour from `start` through every point (straight lines), as
/// indices into `points`; ties keep the lexicographically smallest order. Exhaustive over the
/// permutations, so for a handful of points (InputError beyond 8).
std::vector<std::size_t> shortestTour(const Vec3& start, const std::vector<Vec3>& points);

/// The tour lever (ScoringConfig::tour_size > 1): among the first `tour_size` candidates of
/// `order` (descending utility) whose utility is at least tour_min_ratio x the best's, the one a
/// shortest tour from `camera_now_W` through all of them visits first is moved to the front of
/// `order` (the rest keep their order, for the planner's fallback). With one such candidate, or
/// tour_size 1, `order` is unchanged. Positions are the candidates' camera centres.
void tourFirst(std::vector<std::size_t>& order, const std::vector<CandidateRecord>& candidates,
               const Vec3& camera_now_W, int tour_size, double tour_min_ratio);

/// One candidate's record as rankCandidates fills it: counts, Eq. 2 score, metric, travel and
/// utility (Ranking::Random draws the utility from `random`). plan_status "not_tried".
CandidateRecord scoreCandidate(const views::Candidate& candidate, const evaluation::ViewEvaluation& eval,
                               const scoring::Gain& gain, const RankInputs& in, Rng& random);

/// Rank (paper 3.6, Eq. 2 with the learnt visibility weights and the optional travel cost): fills
/// rec.candidates (one per candidate, in sampling order) with score, metric, utility and travel,
/// and rec.best_score; returns candidate indices in descending utility (stable: ties keep sampling
/// order; then tourFirst with in.tour_size). The utility is score x travel discount (Ranking::Score), metric x travel discount
/// (Ranking::Metric; InputError when an evaluation has no metric), or one uniform draw in [0, 1)
/// per candidate in sampling order from Rng(random_seed) (Ranking::Random, travel ignored).
/// `evals[i]` must belong to `candidates[i]`; InputError otherwise.
std::vector<std::size_t> rankCandidates(IterationRecord& rec, const std::vector<views::Candidate>& candidates,
                                        const std::vector<evaluation::ViewEvaluation>& evals,
                                        const RankInputs& in);
/// Same, with each candidate's gain given: gains[i] = in.visibility.gain(evals[i], camera of
/// candidate i), computed while the evaluation still held its voxel lists, so that `evals` need
/// only the counts and the metric (the loop drops the lists as it goes; all candidates' lists at
/// once were most of a fine-resolution run's memory). InputError when the sizes differ.
/// `exact` (empty: every candidate's evaluation is exact): exact[i] == 0 marks an estimate (the
/// coarse-to-fine evaluation's, EvaluationConfig::coarse_factor); those rank after every exact
/// one, and rec.best_score is the exact ones' best.
std::vector<std::size_t> rankCandidates(IterationRecord& rec, const std::vector<views::Candidate>& candidates,
                                        const std::vector<evaluation::ViewEvaluation>& evals,
                                        const std::vector<scoring::Gain>& gains, const RankInputs& in,
                                        const std::vector<std::uint8_t>& exact = {});

/// Decide: every stop rule of the loop (paper 3.6 and the documented departures in StopConfig).
/// It keeps the per-view revealed counts the stall rule needs, which are part of a run's state.
class StopRule {
 public:
  StopRule(StopConfig config, std::size_t exploration_voxels);

  /// After ranking, before any motion: only the threshold can stop here, and only when the final
  /// view is not visited (StopConfig::visit_final_view false). The threshold is compared with
  /// stopValue(rec).
  StopReason beforeMove(const IterationRecord& rec) const;
  /// After the move: the threshold on stopValue(rec) (the final view was visited), then the stall
  /// rule on rec.realized_voxels, which this call records with the view's precision
  /// (rec.expected_realized of rec.expected_voxels.size()).
  StopReason afterMove(const IterationRecord& rec);
  /// What the threshold is compared with: rec.best_score x precision() (StopConfig::calibrated_views).
  double stopValue(const IterationRecord& rec) const { return rec.best_score * precision(); }
  /// The calibration factor: min(1, realised / expected) summed over the last calibrated_views
  /// visited views recorded so far; 1 with calibrated_views 0, before any view, or when the views
  /// expected nothing.
  double precision() const;
  /// Before an iteration starts: the unknown set and the iteration budget.
  StopReason beforeIteration(std::size_t unknown_voxels, int iterations_done) const;

  /// Voxels revealed by each visited view so far (the stall rule's memory).
  const std::vector<std::size_t>& revealed() const { return revealed_; }
  void restoreRevealed(std::vector<std::size_t> revealed) { revealed_ = std::move(revealed); }
  /// (expected, expected and realised) voxel counts of each visited view (the calibration's memory).
  using Outcome = std::pair<std::size_t, std::size_t>;
  const std::vector<Outcome>& outcomes() const { return outcomes_; }
  void restoreOutcomes(std::vector<Outcome> outcomes) { outcomes_ = std::move(outcomes); }

 private:
  StopConfig cfg_;
  std::size_t exploration_voxels_;
  std::vector<std::size_t> revealed_;
  std::vector<Outcome> outcomes_;
};

/// Sense while moving (paper 4.1): a frame whenever the camera has moved at least
/// step_distance_m or turned at least step_angle_deg since the last frame, and always at the goal.
class SensingSchedule {
 public:
  SensingSchedule(SensingConfig config, const Isometry3& T_W_C_last_frame);
  /// Whether a frame is due at camera pose T (the goal always is).
  bool due(const Isometry3& T_W_C, bool at_goal) const;
  /// Records that a frame was taken at T.
  void sensed(const Isometry3& T_W_C) { last_ = T_W_C; }

 private:
  SensingConfig cfg_;
  double step_angle_rad_;
  Isometry3 last_;
};

/// Measures an executed path waypoint by waypoint into rec.camera_path, camera_path_m,
/// camera_rotation_rad and joint_distance_rad.
class PathMeter {
 public:
  PathMeter(IterationRecord& rec, const VectorX& q_first, const Isometry3& T_first);
  void add(const VectorX& q, const Isometry3& T_W_C);

 private:
  IterationRecord& rec_;
  VectorX prev_q_;
  Isometry3 prev_T_;
};

/// Angle of the rotation between two poses (radians, [0, pi]).
double rotationAngle(const Isometry3& a, const Isometry3& b);

/// Plan's start when the arm's configuration q_now became invalid in the new map (a surface seen
/// for the first time within a link's padding): the executed path `last_path` walked backwards
/// from q_now to its latest state that `is_valid` accepts, q_now first. Empty when q_now is valid,
/// when nothing was executed yet, or when no state of the path is valid.
std::vector<VectorX> retreatPath(const std::vector<VectorX>& last_path, const VectorX& q_now,
                                 const std::function<bool(const VectorX&)>& is_valid);

}  // namespace nbv::exploration

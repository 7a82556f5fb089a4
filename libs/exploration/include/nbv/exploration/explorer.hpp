#pragma once
// The autonomous exploration loop of the paper's Fig. 1:
//   sense -> unknown voxels and clusters (3.2) -> sample views (3.3, Eq. 1) -> evaluate
//   (3.5, Algorithm 1) -> score (3.6, Eq. 2) -> plan to the best, falling back to the next best
//   -> move while sensing (4.1) -> repeat until the best score is below the threshold.

#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "nbv/exploration/config.hpp"
#include "nbv/exploration/interfaces.hpp"
#include "nbv/exploration/records.hpp"
#include "nbv/robot/robot_model.hpp"
#include "nbv/scoring/visibility.hpp"

namespace nbv::exploration {

/// Receives the loop's progress; the CLI writes files and prints from it. Called on the loop's
/// thread; the map passed is valid only during the call.
class ExplorationObserver {
 public:
  virtual ~ExplorationObserver() = default;
  /// After the first frame at the start configuration, before iteration 0.
  virtual void onStart(const map::OccupancyMap& /*map*/, const Isometry3& /*T_W_C*/) {}
  /// A stage of an iteration begins ("sample", "evaluate", "plan", "move").
  virtual void onStage(int /*iteration*/, const char* /*stage*/) {}
  virtual void onIteration(const IterationRecord& /*record*/, const map::OccupancyMap& /*map*/) {}
  virtual void onFinish(const RunSummary& /*summary*/, const map::OccupancyMap& /*map*/) {}
};

/// The loop's own state after a completed iteration. With the map at that point it is everything
/// a run needs to continue exactly as it would have without the break: the random streams are
/// forked per iteration from the seed (Rng::fork), so they need no saving. Resumable runs and a ROS
/// action's preemption save it (io::saveCheckpoint).
struct LoopState {
  RunSummary summary;                 ///< totals of the completed iterations
  map::InnerOuterVolume inner_outer;  ///< Eq. 2's denominator, fixed after the first frame
  Vec3 last_view_W = Vec3::Zero();    ///< camera position of the last visited view (or the start)
  /// Camera positions of the start and every visited view, kept when sampling.exclude_visited_m > 0.
  std::vector<Vec3> visited_W;
  std::vector<std::size_t> revealed;  ///< StopRule's memory
  std::vector<std::pair<std::size_t, std::size_t>> outcomes;  ///< StopRule's calibration memory
  std::vector<VectorX> last_path;     ///< the last executed joint path (retreatPath)
  scoring::VisibilityWeights::MissMap misses;  ///< the learnt visibility (VisibilityWeights)
  scoring::VisibilityWeights::MissMap no_return_misses;  ///< its no-return misses
  /// The no-return space (evaluation::NoReturnSpace::indices(); learning.no_return_space).
  std::vector<std::uint32_t> no_return_space;
  int consecutive_arm_faults = 0;
};

/// LoopState's fields (records.hpp's declaration pattern), all in checkpoint/state.json "loop".
/// `S` is LoopState or const LoopState.
template <class V, class S>
DeclarationOf<S, LoopState> declare(V& v, S& s) {
  constexpr unsigned L = kLoopCheckpoint;
  v.object("summary", L, "the totals of the completed iterations (RunSummary's checkpoint fields)",
           [&](auto& sub) { declare(sub, s.summary); });
  v.object("inner_outer", L, "Eq. 2's denominator", [&](auto& sub) {
    sub("inner", s.inner_outer.inner, L, "inner voxels");
    sub("outer", s.inner_outer.outer, L, "outer voxels");
    sub("inner_m3", s.inner_outer.inner_m3, L, "inner volume");
    sub("outer_m3", s.inner_outer.outer_m3, L, "outer volume");
  });
  v("last_view_W", s.last_view_W, L, "camera position of the last visited view (or the start)");
  // Absent in checkpoints of runs without sampling.exclude_visited_m (and those written before it).
  v("visited_W", s.visited_W, L | kOmitEmpty, "camera positions of the start and the visited views (sampling.exclude_visited_m)");
  v("revealed", s.revealed, L, "the stop rule's memory: voxels revealed per iteration");
  // Absent in checkpoints written before the calibrated stop (stop.calibrated_views) existed.
  v("outcomes", s.outcomes, L | kOmitEmpty, "the calibrated stop's memory: [expected, expected and realised]");
  v("last_path", s.last_path, L, "the last executed joint path (rad)");
  v("misses", s.misses, L | kCheckpointBinary, "the learnt visibility: {voxel, directions}, sorted by voxel");
  // Absent in checkpoints written before learning.no_return existed.
  v("no_return_misses", s.no_return_misses, L | kOmitEmpty | kCheckpointBinary,
    "the learnt visibility's no-return misses (learning.no_return), the same way");
  // Absent in checkpoints written before learning.no_return_space existed.
  // In state.json before it had a binary section (still read from there, io's checkpoint).
  v("no_return_space", s.no_return_space, L | kOmitEmpty | kCheckpointBinary,
    "where rays return nothing (learning.no_return_space): filter-grid linear indices, ascending");
  v("consecutive_arm_faults", s.consecutive_arm_faults, L, "arm faults in a row");
}

/// The ranked candidates of the next iteration (Explorer::proposeViews).
struct ViewProposal {
  /// The would-be iteration's clusters, sampling statistics, candidates (score, utility, travel;
  /// plan_status "not_tried") and best_score; nothing is chosen, planned or moved.
  IterationRecord record;
  std::vector<std::size_t> order;  ///< candidate indices, best first (rankCandidates)
  /// Eq. 2's stop rule on this proposal: the best score (x the calibration, StopRule::stopValue)
  /// is under stop.score_threshold, or there is no candidate. step() would end the run here
  /// (after visiting the best view when stop.visit_final_view is true).
  bool done = false;
  /// Only with proposeViews(ProposalPath::Plan): the joint path step() would move, from the arm's
  /// current configuration (a retreat along the last path first, when step() would take one) to
  /// the camera pose of record.candidates[*record.chosen], the first in `order` the planner reached
  /// within stop.max_plan_attempts (each tried candidate's plan_status says how it went). A path
  /// along the camera's straight line may end in another IK solution of that pose than the
  /// candidate's `joints`. Empty, with record.chosen unset, when every attempt failed.
  std::vector<VectorX> path;
};

/// Whether proposeViews() also plans, as step() would, to the candidates it ranked.
enum class ProposalPath { None, Plan };

/// What an advisor-mode frame is (Explorer::capture).
enum class CaptureKind {
  View,      ///< the arm stands at a view the user's motion stack chose
  OnTheWay,  ///< a frame while the arm moves (sensing on the way): no view, no distance
};

/// What one Explorer::capture() changed in the map.
struct CaptureResult {
  Isometry3 T_W_C = Isometry3::Identity();  ///< camera pose of the frame (from the arm's joints)
  std::size_t revealed = 0;                 ///< exploration-volume voxels unknown before, known after
  std::size_t self_filtered_points = 0;     ///< points on the arm's own shapes (sensor.self_filter)
  /// Straight line from the camera position of the previous capture (or the start frame), the
  /// Table 1 distance of a view the user's motion stack chose.
  double pose_distance_m = 0;
  /// The view was the last proposal's best (within half a voxel and 1 degree): its prediction was
  /// checked against the map, and the expected voxels still unknown (missed_voxels) fed the learnt
  /// visibility, as after an autonomous view.
  bool advised_view = false;
  std::size_t missed_voxels = 0;
  map::VolumeStats stats_after;
};

/// A caller's own ranking of one iteration's candidates (a researcher's metric, the Python door):
/// gets the map and, in sampling order, the candidates as the engine ranked them (pose, joints,
/// counts, Eq. 2 score, metric, travel) and their evaluations (the voxel lists are dropped), and
/// returns one utility per candidate, higher first. It replaces
/// only the order the planner tries: every candidate's Eq. 2 score, best_score and so the stop
/// rule (paper 3.6) stay the engine's. A wrong number of utilities or a non-finite one is an
/// InputError naming "ranking". The hook may throw StopExploring to end the run there
/// (StopReason::ChooserStopped, a decision, not a failure): the iteration in progress is dropped, as
/// after requestStop(), so the run's records end with the last visited view.
using RankingHook = std::function<std::vector<double>(const map::OccupancyMap& map,
                                                      const std::vector<CandidateRecord>& candidates,
                                                      const std::vector<evaluation::ViewEvaluation>& evals)>;

/// Thrown by a RankingHook (or ChoiceHook) whose chooser (a person at `nbv human`) judges the
/// scene explored.
struct StopExploring {};

/// Whether a camera pose a chooser would place is a view the loop can go to (ChoiceContext::check).
struct PlacementCheck {
  bool ok() const { return reason.empty(); }
  /// Empty when accepted; else why not, beginning with one of "outside the exploration workspace",
  /// "camera in collision with occupied space", "camera in collision with unknown space",
  /// "no IK solution", "arm in collision".
  std::string reason;
  VectorX joints;  ///< accepted: the IK solution the plan goes to (the valid one nearest the arm's joints)
};

/// What a ChoiceHook sees of one iteration. The references are valid during the call only.
struct ChoiceContext {
  int iteration;
  const map::OccupancyMap& map;
  /// As a RankingHook's: the sampled candidates in sampling order, as the engine ranked them.
  const std::vector<CandidateRecord>& candidates;
  const std::vector<evaluation::ViewEvaluation>& evals;
  /// Checks a camera pose against this iteration's map snapshot and arm configuration, as a
  /// placed view is checked: the view sampler's workspace tests (views::checkViewPose: reach
  /// shell, front hemisphere, minimum height), the camera's own voxel (an obstacle as the planner
  /// sees it: occupied, or unknown in the exploration volume with planning.unknown_is_obstacle),
  /// IK, and the arm at the IK solution (the planner's goal check). Deterministic: the IK's random
  /// restarts come from the iteration's own stream. Call it on the hook's thread only.
  std::function<PlacementCheck(const Isometry3& T_W_C)> check;
};

/// A chooser's decision for one iteration (ChoiceHook).
struct Choice {
  /// One per candidate, as a RankingHook returns; empty keeps the engine's ranking.
  std::vector<double> utilities;
  /// A view the chooser placed instead of picking one: it must pass ChoiceContext::check (an
  /// InputError naming "placed view" and the reason otherwise). It is evaluated and scored like
  /// the sampled candidates, appended to the iteration's candidates (cluster -1) and tried first;
  /// when its plan fails (recorded as every failed plan is), the sampled ones follow in ranking
  /// order. best_score and so the stop rule stay the sampled candidates'.
  std::optional<Isometry3> placed;
};

/// A chooser that may rank the candidates (as a RankingHook) or place a view of its own (`nbv
/// human`'s place mode, `nbv explore --place`); it may throw StopExploring.
using ChoiceHook = std::function<Choice(const ChoiceContext& context)>;

/// Runs one exploration. run() does it all; start(), step() and finish() are the same loop one
/// iteration at a time for front ends that interleave it with their own work (a ROS action server
/// publishing feedback, a run saved after each iteration). Not thread-safe, one run per object,
/// except requestStop(), which may be called from any thread or a signal handler.
class Explorer {
 public:
  Explorer(ExplorationConfig config, const robot::RobotModel& robot, const Aabb& exploration_volume,
           CameraInterface& camera, ArmInterface& arm);
  ~Explorer();

  /// Runs to a stop condition: start() (unless resume() came first), step() until it returns a
  /// reason, finish(). This is the loop every front end runs. `between_iterations`, when given, is
  /// called after start() or resume() and after every completed iteration, never after one that
  /// stopped the run: where a front end saves its checkpoint (the state is then exactly the one
  /// a resume continues from), or releases a lock for its services. Failures of the world (a
  /// planner error, a camera that keeps giving no frame) end the run with a named StopReason and
  /// the message in RunSummary::error; what was recorded so far has already gone to the observer.
  /// InputError (bad config) and exceptions from `between_iterations` propagate.
  RunSummary run(ExplorationObserver* observer = nullptr, const std::function<void()>& between_iterations = {});

  /// Takes the first frame at the start configuration and fixes Eq. 2's denominator. Returns
  /// StopReason::None, or the reason the run cannot begin (sensor failure, error).
  StopReason start(ExplorationObserver* observer = nullptr);
  /// One iteration of Fig. 1. Returns StopReason::None to go on. An iteration cut short by
  /// requestStop() (checked between stages, never during a map update or a motion) is not
  /// recorded and is redone by a resumed run.
  StopReason step(ExplorationObserver* observer = nullptr);
  /// Completes the summary (stop reason, time, final statistics) and tells the observer.
  RunSummary finish(StopReason reason, ExplorationObserver* observer = nullptr);

  /// Samples, evaluates and ranks the next iteration's candidates exactly as step() would from the
  /// current map and arm configuration, without planning or moving (a ROS ~next_best_view service,
  /// a preview). Changes no state: the next step() makes the same decision. Call after start() or
  /// resume(). Failures of the world propagate as exceptions (RunError); InputError as ever.
  /// ProposalPath::Plan also plans to the ranked candidates with step()'s seeds, on the same map
  /// snapshot (ViewProposal::path): a user's motion stack can execute or check the path step()
  /// would move.
  ViewProposal proposeViews(ProposalPath path = ProposalPath::None);

  /// Advisor mode: the user's own motion stack moves the arm, the engine maps and advises. Takes one
  /// frame at the arm's current configuration and integrates it (self-filter included); the first
  /// call is the run's start() (Eq. 2's denominator is fixed after it). A View's camera position
  /// becomes the last view, from which proposeViews() measures travel; a View at the last
  /// proposal's best pose also feeds the learnt visibility (CaptureResult::advised_view). Captures
  /// record no iteration. RunError when the camera gives no frame (kSenseAttempts tries) or the map
  /// rejects it.
  CaptureResult capture(CaptureKind kind = CaptureKind::View, ExplorationObserver* observer = nullptr);
  /// Ranks by `hook` from the next iteration on (step() and proposeViews()); empty: the configured
  /// ranking (scoring.type). Candidates with equal utilities keep sampling order.
  void setRankingHook(RankingHook hook);
  /// Chooses by `hook` from the next iteration on: a RankingHook that may also place a view
  /// (Choice::placed). It replaces a RankingHook, and setRankingHook replaces it; empty: the
  /// configured ranking.
  void setChoiceHook(ChoiceHook hook);

  /// Asks the loop to stop at its next safe point with StopReason::Interrupted. Lock-free and
  /// async-signal-safe.
  void requestStop() noexcept;

  /// The state after the last completed iteration (or after start()).
  LoopState state() const;
  /// Continues a saved run instead of start() (no onStart: the observer resumes too): `map` is the
  /// map saved with `state` (same resolution and exploration volume as the config's; InputError
  /// otherwise). The arm and the camera must be where they were when the state was saved.
  void resume(LoopState state, std::unique_ptr<map::OccupancyMap> map);

  const map::OccupancyMap& map() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace nbv::exploration

namespace nbv::exploration {

/// Forwards every event to several observers in order (e.g. the file writer and a progress line).
class ObserverList : public ExplorationObserver {
 public:
  explicit ObserverList(std::vector<ExplorationObserver*> observers) : observers_(std::move(observers)) {}
  void onStart(const map::OccupancyMap& m, const Isometry3& T) override {
    for (auto* o : observers_) o->onStart(m, T);
  }
  void onStage(int i, const char* s) override {
    for (auto* o : observers_) o->onStage(i, s);
  }
  void onIteration(const IterationRecord& r, const map::OccupancyMap& m) override {
    for (auto* o : observers_) o->onIteration(r, m);
  }
  void onFinish(const RunSummary& s, const map::OccupancyMap& m) override {
    for (auto* o : observers_) o->onFinish(s, m);
  }

 private:
  std::vector<ExplorationObserver*> observers_;
};

}  // namespace nbv::exploration

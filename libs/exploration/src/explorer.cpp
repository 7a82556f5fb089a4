#include "nbv/exploration/explorer.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "nbv/core/error.hpp"
#include "nbv/core/rng.hpp"
#include "nbv/core/timer.hpp"
#include "nbv/map/clusters.hpp"
#include "nbv/planning/collision_checker.hpp"

namespace nbv::exploration {

const char* toString(StopReason r) {
  switch (r) {
    case StopReason::None: return "none";
    case StopReason::ScoreBelowThreshold: return "score_below_threshold";
    case StopReason::MaxIterations: return "max_iterations";
    case StopReason::NoCandidates: return "no_candidates";
    case StopReason::NoUnknownVoxels: return "no_unknown_voxels";
    case StopReason::AllPlansFailed: return "all_plans_failed";
    case StopReason::NoProgress: return "no_progress";
    case StopReason::Error: return "error";
  }
  return "unknown";
}

namespace {

// Stream ids for Rng::fork, so that each consumer of randomness has its own reproducible stream
// and adding draws to one stage never shifts another's.
constexpr std::uint64_t kSamplingStream = 1;
constexpr std::uint64_t kPlanningStream = 2;

double rotationAngle(const Isometry3& a, const Isometry3& b) {
  return Eigen::AngleAxisd(a.rotation().transpose() * b.rotation()).angle();
}

}  // namespace

// The loop of the paper's Fig. 1 as stages: sample -> evaluate -> rank -> plan -> move (sensing
// on the way) -> decide. Each stage reads and writes the iteration's record; decide() holds every
// stop rule, and run() has the one exit path.
struct Explorer::Impl {
  ExplorationConfig cfg;
  const robot::RobotModel& robot;
  CameraInterface& camera;
  ArmInterface& arm;
  std::unique_ptr<map::OccupancyMap> map;
  std::unique_ptr<evaluation::ViewEvaluator> evaluator;
  std::unique_ptr<scoring::Scorer> scorer;
  planning::MotionPlanner planner;
  scoring::VisibilityWeights visibility;
  map::InnerOuterVolume inner_outer;
  Rng root;
  Vec3 last_view_W = Vec3::Zero();     // camera position of the last visited view (or the start)
  std::vector<std::size_t> revealed;   // realised voxels per visited view, for the stall rule
  std::vector<VectorX> last_path;      // the last executed joint path (retreatPath)

  Impl(ExplorationConfig c, const robot::RobotModel& r, const Aabb& volume, CameraInterface& cam,
       ArmInterface& a)
      : cfg(std::move(c)),
        robot(r),
        camera(cam),
        arm(a),
        map(map::makeOccupancyMap(cfg.map, volume)),
        evaluator(evaluation::makeEvaluator(cfg.evaluation, cfg.camera)),
        scorer(scoring::makeScorer(cfg.scoring)),
        planner(r, cfg.planning),
        visibility(map->explorationGrid(), cfg.learning),
        root(cfg.seed) {}

  /// Captures one frame and integrates it; returns the integration time.
  double senseOnce() {
    std::optional<PointCloud> cloud = camera.capture();
    if (!cloud) throw RunError("camera produced no frame");
    Stopwatch sw;
    try {
      map->integrate(*cloud);
    } catch (const InputError& e) {
      // A frame the map cannot take is the sensor's fault, not the user's: the run fails.
      throw RunError(std::string("frame rejected by the map: ") + e.what());
    }
    return sw.elapsedMs();
  }

  RunSummary run(ExplorationObserver* obs) {
    RunSummary summary;
    Stopwatch total;
    StopReason reason = StopReason::None;
    try {
      senseOnce();
      // Eq. 2's denominator is fixed for the run (paper 3.6: "computed before the exploration
      // begins"). Before any frame every voxel is inner, which would make the normalisation
      // ignore the outer weight altogether, so it is taken after the first frame at the start
      // pose, the state the first decision is made in.
      inner_outer = map::computeInnerOuter(*map);
      const Isometry3 T_start = robot.cameraPose(arm.joints());
      last_view_W = T_start.translation();
      if (obs) obs->onStart(*map, T_start);

      while (reason == StopReason::None) {
        std::vector<map::VoxelIndex> unknown = map->unknownVoxels();
        if (unknown.empty()) {
          reason = StopReason::NoUnknownVoxels;
          break;
        }
        if (summary.iterations >= cfg.stop.max_iterations) {
          reason = StopReason::MaxIterations;
          break;
        }
        IterationRecord rec;
        rec.iteration = summary.iterations;
        reason = iterate(rec, unknown, obs);
        accumulate(summary, rec);
        if (obs) obs->onIteration(rec, *map);
      }
    } catch (const InputError&) {
      throw;
    } catch (const std::exception& e) {
      spdlog::error("exploration failed in iteration {}: {}", summary.iterations, e.what());
      reason = StopReason::Error;
      summary.error = e.what();
    }
    summary.stop_reason = reason;
    summary.total_time_s = total.elapsedS();
    summary.final_stats = map->stats();
    if (obs) obs->onFinish(summary, *map);
    return summary;
  }

  static void accumulate(RunSummary& s, const IterationRecord& rec) {
    ++s.iterations;
    s.views += rec.visited ? 1 : 0;
    s.final_best_score = rec.best_score;
    s.pose_distance_m += rec.pose_distance_m;
    s.camera_path_m += rec.camera_path_m;
    s.joint_distance_rad += rec.joint_distance_rad;
    s.camera_rotation_rad += rec.camera_rotation_rad;
    s.planning_failures += rec.plan_failures;
  }

  /// One iteration of Fig. 1; returns the stop decision (None: go on). A RunError thrown by a
  /// stage ends the run through run()'s handler with what was recorded so far.
  StopReason iterate(IterationRecord& rec, const std::vector<map::VoxelIndex>& unknown, ExplorationObserver* obs) {
    const VectorX q_now = arm.joints();
    const Isometry3 T_now = robot.cameraPose(q_now);
    // One collision snapshot per iteration: the sampler's goal check and the planner agree.
    if (obs) obs->onStage(rec.iteration, "sample");
    Stopwatch sw;
    const planning::CollisionChecker checker(robot, *map, cfg.planning.collision);
    const views::SamplingResult sampled = sample(rec, unknown, checker, q_now);
    rec.sample_ms = sw.elapsedMs();
    if (sampled.candidates.empty()) return StopReason::NoCandidates;

    if (obs) obs->onStage(rec.iteration, "evaluate");
    sw.reset();
    std::vector<evaluation::ViewEvaluation> evals = evaluate(sampled);
    const std::vector<std::size_t> order = rank(rec, sampled, evals, T_now);
    rec.eval_ms = sw.elapsedMs();
    if (const StopReason r = decide(rec, /*after_move=*/false); r != StopReason::None) return r;

    if (obs) obs->onStage(rec.iteration, "plan");
    sw.reset();
    planning::PlanResult plan = planBest(rec, order, checker, q_now);
    rec.plan_ms = sw.elapsedMs();
    if (!rec.chosen) return StopReason::AllPlansFailed;
    rec.expected_voxels = std::move(evals[*rec.chosen].expected_voxels);

    if (obs) obs->onStage(rec.iteration, "move");
    move(plan.interpolated, unknown, rec);
    rec.missed_voxels = visibility.recordVisit(rec.expected_voxels, *map, last_view_W);
    return decide(rec, /*after_move=*/true);
  }

  /// Sample (paper 3.3, Eq. 1): clusters of the unknown voxels, then candidates whose goal passes
  /// the planner's own collision check, so that every candidate can be ranked and planned to.
  views::SamplingResult sample(IterationRecord& rec, const std::vector<map::VoxelIndex>& unknown,
                               const planning::CollisionChecker& checker, const VectorX& q_now) {
    rec.clusters = map::clusterUnknown(unknown, map->explorationGrid());
    Rng sample_rng = root.fork(kSamplingStream).fork(static_cast<std::uint64_t>(rec.iteration));
    views::SamplingResult sampled =
        views::sampleViews(*map, rec.clusters, robot, cfg.camera, q_now, cfg.sampling, sample_rng,
                           [&checker](const VectorX& q) { return checker.isValid(q); });
    rec.sampling = sampled.stats;
    return sampled;
  }

  /// Evaluate (paper 3.5, Algorithm 1), every candidate in parallel.
  std::vector<evaluation::ViewEvaluation> evaluate(const views::SamplingResult& sampled) const {
    std::vector<Isometry3> poses;
    poses.reserve(sampled.candidates.size());
    for (const auto& c : sampled.candidates) poses.push_back(c.T_W_C);
    const evaluation::EvaluationContext ctx(*map);
    return evaluation::evaluateAll(*evaluator, ctx, poses, cfg.evaluation.threads);
  }

  /// Rank (paper 3.6, Eq. 2, with the learnt visibility weights and the optional travel cost):
  /// fills every candidate's score and utility and the iteration's best score; returns the
  /// candidates in descending utility (stable: ties keep sampling order).
  std::vector<std::size_t> rank(IterationRecord& rec, const views::SamplingResult& sampled,
                                const std::vector<evaluation::ViewEvaluation>& evals, const Isometry3& T_now) const {
    rec.candidates.resize(evals.size());
    rec.best_score = 0;
    for (std::size_t i = 0; i < evals.size(); ++i) {
      CandidateRecord& c = rec.candidates[i];
      c.candidate = sampled.candidates[i];
      c.n_first = evals[i].n_first;
      c.n_posterior = evals[i].n_posterior;
      c.score = scorer->score(visibility.gain(evals[i], c.candidate.T_W_C.translation()), inner_outer,
                              map->resolution());
      c.travel_m = (c.candidate.T_W_C.translation() - T_now.translation()).norm();
      c.utility = c.score * scoring::travelDiscount(c.travel_m, cfg.scoring.travel_cost_per_m);
      rec.best_score = std::max(rec.best_score, c.score);
    }
    std::vector<std::size_t> order(rec.candidates.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return rec.candidates[a].utility > rec.candidates[b].utility;
    });
    return order;
  }

  /// Plan to the best, then the next best (paper Fig. 1), up to max_plan_attempts; sets
  /// rec.chosen on success. When the frames of the last move made the arm's own configuration
  /// invalid in the new map (a surface first seen within the padding of a link, typically the
  /// floor outside the exploration volume), every plan would fail on its start: the arm then
  /// leaves the way it came, back along the last executed path to its latest state that is
  /// valid in this map, and plans from there (rec.retreat_states).
  planning::PlanResult planBest(IterationRecord& rec, const std::vector<std::size_t>& order,
                                const planning::CollisionChecker& checker, const VectorX& q_now) const {
    const std::vector<VectorX> retreat = retreatPath(checker, q_now);
    const VectorX& q_from = retreat.empty() ? q_now : retreat.back();
    planning::PlanResult plan;
    const int attempts = std::min<int>(cfg.stop.max_plan_attempts, static_cast<int>(order.size()));
    for (int k = 0; k < attempts; ++k) {
      const std::size_t ci = order[static_cast<std::size_t>(k)];
      const std::uint64_t plan_seed =
          root.fork(kPlanningStream).fork(static_cast<std::uint64_t>(rec.iteration) * 1000 + k).seed();
      plan = planner.plan(checker, q_from, rec.candidates[ci].candidate.joints, plan_seed);
      ++rec.plan_attempts;
      rec.candidates[ci].plan_status = planning::toString(plan.status);
      if (plan.ok()) {
        rec.chosen = ci;
        if (!retreat.empty()) {
          rec.retreat_states = retreat.size() - 1;
          std::vector<VectorX> path = retreat;
          path.insert(path.end(), plan.interpolated.begin() + 1, plan.interpolated.end());
          plan.interpolated = std::move(path);
        }
        return plan;
      }
      ++rec.plan_failures;
      spdlog::debug("iteration {}: plan to candidate {} failed: {} {}", rec.iteration, ci,
                    planning::toString(plan.status), plan.message);
    }
    return plan;
  }

  /// Empty when q_now is valid (or nothing was executed yet); else the last executed path from
  /// q_now backwards to its latest state valid for `checker`, q_now first (empty when none is).
  std::vector<VectorX> retreatPath(const planning::CollisionChecker& checker, const VectorX& q_now) const {
    if (last_path.empty() || checker.isValid(q_now)) return {};
    for (std::size_t i = last_path.size() - 1; i-- > 0;) {
      if (!checker.isValid(last_path[i])) continue;
      std::vector<VectorX> back(last_path.rbegin(), last_path.rbegin() + static_cast<std::ptrdiff_t>(last_path.size() - i));
      back.front() = q_now;  // the arm's reported configuration, which the path starts from
      return back;
    }
    return {};
  }

  /// Every stop rule of the loop (paper 3.6 and the documented departures in StopConfig).
  /// Before the move only the threshold can stop, and only when the final view is not visited.
  StopReason decide(const IterationRecord& rec, bool after_move) {
    const bool below = rec.best_score < cfg.stop.score_threshold;
    if (!after_move) return below && !cfg.stop.visit_final_view ? StopReason::ScoreBelowThreshold : StopReason::None;
    if (below) return StopReason::ScoreBelowThreshold;
    revealed.push_back(rec.realized_voxels.size());
    const auto n = static_cast<std::size_t>(cfg.stop.stall_iterations);
    if (n > 0 && revealed.size() >= n) {
      const std::size_t recent =
          std::accumulate(revealed.end() - static_cast<std::ptrdiff_t>(n), revealed.end(), std::size_t{0});
      if (double(recent) < cfg.stop.stall_fraction * double(map->explorationGrid().count()))
        return StopReason::NoProgress;
    }
    return StopReason::None;
  }

  /// Move while sensing (paper 4.1): a frame whenever the camera has moved or turned far enough
  /// since the last one, and always at the goal; then the voxels this revealed.
  void move(const std::vector<VectorX>& path, const std::vector<map::VoxelIndex>& unknown_before,
            IterationRecord& rec) {
    Stopwatch sw;
    double integrate_ms = 0;
    const double step_angle = cfg.sensing.step_angle_deg * M_PI / 180.0;
    Isometry3 last_sensed = robot.cameraPose(path.front());
    Isometry3 prev = last_sensed;
    VectorX prev_q = path.front();
    rec.joint_path = path;
    rec.camera_path.reserve(path.size());
    rec.camera_path.push_back(prev.translation());
    auto at_waypoint = [&](std::size_t i) {
      const Isometry3 T = robot.cameraPose(path[i]);
      if (i > 0) {
        rec.camera_path_m += (T.translation() - prev.translation()).norm();
        rec.camera_rotation_rad += rotationAngle(prev, T);
        rec.joint_distance_rad += (path[i] - prev_q).norm();
        rec.camera_path.push_back(T.translation());
      }
      prev = T;
      prev_q = path[i];
      const bool at_goal = i + 1 == path.size();
      const bool due = cfg.sensing.sense_while_moving &&
                       ((T.translation() - last_sensed.translation()).norm() >= cfg.sensing.step_distance_m ||
                        rotationAngle(last_sensed, T) >= step_angle);
      if (at_goal || due) {
        integrate_ms += senseOnce();
        rec.sensing_poses.push_back(T);
        last_sensed = T;
      }
    };
    const ExecutionResult exec = arm.followPath(path, at_waypoint);
    if (!exec.completed) throw RunError("arm stopped at waypoint " + std::to_string(exec.reached) + ": " + exec.message);
    rec.visited = true;
    last_path = path;
    const Vec3 view_W = robot.cameraPose(path.back()).translation();
    rec.pose_distance_m = (view_W - last_view_W).norm();
    last_view_W = view_W;
    rec.integrate_ms = integrate_ms;
    rec.move_ms = sw.elapsedMs() - integrate_ms;
    for (const auto& idx : unknown_before)
      if (map->state(idx) != map::VoxelState::Unknown) rec.realized_voxels.push_back(idx);
  }
};

namespace {
/// A config built in code is checked like one read from a file (same messages, "config: stop: ...").
ExplorationConfig validated(ExplorationConfig c) {
  c.validate("config");
  return c;
}
}  // namespace

Explorer::Explorer(ExplorationConfig config, const robot::RobotModel& robot, const Aabb& exploration_volume,
                   CameraInterface& camera, ArmInterface& arm)
    : impl_(std::make_unique<Impl>(validated(std::move(config)), robot, exploration_volume, camera, arm)) {}

Explorer::~Explorer() = default;

RunSummary Explorer::run(ExplorationObserver* observer) { return impl_->run(observer); }

const map::OccupancyMap& Explorer::map() const { return *impl_->map; }

}  // namespace nbv::exploration

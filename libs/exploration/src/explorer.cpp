#include "nbv/exploration/explorer.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <tuple>
#include <utility>

#include "nbv/core/error.hpp"
#include "nbv/core/parallel.hpp"
#include "nbv/core/rng.hpp"
#include "nbv/core/timer.hpp"
#include "nbv/evaluation/coarse_summary.hpp"
#include "nbv/map/clusters.hpp"
#include "nbv/exploration/self_filter.hpp"
#include "nbv/exploration/stages.hpp"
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
    case StopReason::SensorFailure: return "sensor_failure";
    case StopReason::ArmFailure: return "arm_failure";
    case StopReason::Interrupted: return "interrupted";
    case StopReason::ChooserStopped: return "stopped_by_chooser";
    case StopReason::Error: return "error";
  }
  return "unknown";
}

Isometry3 poseOf(const PlacedView& v, const std::string& where) {
  const Vec3 p(v.position[0], v.position[1], v.position[2]);
  Quat q(v.quaternion[0], v.quaternion[1], v.quaternion[2], v.quaternion[3]);
  if (!p.allFinite()) throw InputError(where, "position", "must be finite");
  if (!q.coeffs().allFinite() || q.norm() < 1e-9) throw InputError(where, "quaternion", "must be a finite, non-zero w x y z");
  q.normalize();
  Isometry3 T = Isometry3::Identity();
  T.linear() = q.toRotationMatrix();
  T.translation() = p;
  return T;
}

bool isFailure(StopReason r) {
  return r == StopReason::Error || r == StopReason::SensorFailure || r == StopReason::ArmFailure;
}

namespace {

// Stream ids for Rng::fork, so that each consumer of randomness has its own reproducible stream
// and adding draws to one stage never shifts another's.
constexpr std::uint64_t kSamplingStream = 1;
constexpr std::uint64_t kPlanningStream = 2;
constexpr std::uint64_t kRankingStream = 3;  // scoring.type random
constexpr std::uint64_t kPlacementStream = 4;  // the IK restarts of a placed view's check

// The camera gave no frame kSenseAttempts times in a row.
struct SensorFailure : RunError {
  using RunError::RunError;
};

// requestStop() was seen at a stage boundary: the iteration in progress is dropped.
struct Interrupt {};

}  // namespace

// The loop of the paper's Fig. 1 as stages: sample -> evaluate -> rank -> plan -> move (sensing
// on the way) -> decide. The decisions are the units of stages.hpp; this composes them with the
// camera, the arm and the map, and keeps the loop's state (LoopState) between iterations.
struct Explorer::Impl {
  ExplorationConfig cfg;
  const robot::RobotModel& robot;
  CameraInterface& camera;
  ArmInterface& arm;
  std::unique_ptr<map::OccupancyMap> map;
  std::unique_ptr<evaluation::ViewEvaluator> evaluator;
  std::unique_ptr<scoring::Scorer> scorer;
  std::optional<SelfFilter> self_filter;  // sensor.self_filter
  planning::MotionPlanner planner;
  scoring::VisibilityWeights visibility;
  std::optional<evaluation::NoReturnSpace> no_return_space;  // ExplorationConfig::predictsReturns
  std::optional<evaluation::CoarseSummary> coarse_summary;  // evaluation.coarse_factor > 1, from the first evaluation
  StopRule stop_rule;
  Rng root;
  double between_ms = 0;  // Explorer::run's between_iterations before the next step (its record's)
  LoopState st;  // its revealed and misses live in stop_rule and visibility; state() gathers them
  Stopwatch total;
  std::atomic<bool> stop_requested{false};
  bool started = false;  // start() or resume() ran: run() continues, capture() does not start again
  // The last proposal's best view, which an advisor-mode capture there learns from (capture()).
  std::optional<Isometry3> proposed_best;
  ChoiceHook choice_hook;
  struct Evaluated;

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
        stop_rule(cfg.stop, map->explorationGrid().count()),
        root(cfg.seed) {
    if (cfg.sensor.self_filter) self_filter.emplace(robot, cfg.sensor.self_filter_padding_m);
    if (cfg.predictsReturns()) no_return_space.emplace(map->filterGrid());
  }

  /// The iteration's evaluation context, with the no-return space when evaluations use it.
  evaluation::EvaluationContext context(const map::UnknownSet& unknown) const {
    return evaluation::EvaluationContext(*map, unknown, evaluator->needs(), no_return_space ? &*no_return_space : nullptr);
  }

  void checkStop() const {
    if (stop_requested.load(std::memory_order_relaxed)) throw Interrupt{};
  }

  /// Time of one senseOnce(): the camera's capture (all attempts; the simulator's rendering) and
  /// the map update, apart.
  struct SenseTimes {
    double capture_ms = 0, integrate_ms = 0;
    std::size_t self_filtered = 0;  // points the self-filter removed
    std::size_t no_return_missed = 0;  // voxels a no-return ray taught a miss (VisibilityWeights)
  };

  /// Captures one frame and integrates it. A camera with no frame is asked again, kSenseAttempts
  /// times in all.
  SenseTimes senseOnce() {
    SenseTimes t;
    std::optional<PointCloud> cloud;
    // The frame's joint state for the self-filter: the arm stands still while the loop senses.
    const VectorX q = arm.joints();
    Stopwatch capture;
    for (int attempt = 0; attempt < kSenseAttempts && !cloud; ++attempt) {
      cloud = camera.capture();
      if (!cloud) spdlog::warn("camera produced no frame (attempt {} of {})", attempt + 1, kSenseAttempts);
    }
    t.capture_ms = capture.elapsedMs();
    if (!cloud) throw SensorFailure("camera produced no frame " + std::to_string(kSenseAttempts) + " times in a row");
    Stopwatch sw;
    if (self_filter) t.self_filtered = self_filter->apply(*cloud, q);
    // Under sensor.no_return: ignore the map never sees the no-return rays; the learning may.
    std::vector<Vec3f> no_return;
    if (!cfg.sensor.clearsNoReturn()) no_return.swap(cloud->no_return_W);
    try {
      map->integrate(*cloud);
    } catch (const InputError& e) {
      // A frame the map cannot take is the sensor's fault, not the user's: the run fails.
      throw RunError(std::string("frame rejected by the map: ") + e.what());
    }
    t.integrate_ms = sw.elapsedMs();
    t.no_return_missed = visibility.recordNoReturn(cloud->origin_W, no_return, *map);
    if (no_return_space) no_return_space->record(cloud->origin_W, no_return, *map);
    return t;
  }

  /// Runs `body`, turning a failure of the world into its stop reason (InputError and IoError
  /// propagate).
  template <typename F>
  StopReason guarded(const char* what, F&& body) {
    try {
      return body();
    } catch (const Interrupt&) {
      return StopReason::Interrupted;
    } catch (const StopExploring&) {
      return StopReason::ChooserStopped;
    } catch (const InputError&) {
      throw;
    } catch (const IoError&) {
      throw;  // an observer's disk is full: the front end's to record, the run stays resumable
    } catch (const SensorFailure& e) {
      return fail(what, e, StopReason::SensorFailure);
    } catch (const std::exception& e) {
      return fail(what, e, StopReason::Error);
    }
  }

  StopReason fail(const char* what, const std::exception& e, StopReason reason) {
    spdlog::error("exploration failed in {} {}: {}", what, st.summary.iterations, e.what());
    st.summary.error = e.what();
    return reason;
  }

  StopReason start(ExplorationObserver* obs) {
    started = true;
    total.reset();
    return guarded("start", [&] {
      senseOnce();
      // Eq. 2's denominator is fixed for the run (paper 3.6: "computed before the exploration
      // begins"). Before any frame every voxel is inner, which would make the normalisation
      // ignore the outer weight altogether, so it is taken after the first frame at the start
      // pose, the state the first decision is made in.
      st.inner_outer = map::computeInnerOuter(*map);
      const Isometry3 T_start = robot.cameraPose(arm.joints());
      st.last_view_W = T_start.translation();
      if (cfg.sampling.exclude_visited_m > 0) st.visited_W.push_back(st.last_view_W);
      if (obs) obs->onStart(*map, T_start);
      return StopReason::None;
    });
  }

  StopReason step(ExplorationObserver* obs) {
    return guarded("iteration", [&] {
      checkStop();
      const map::UnknownSet unknown = map::UnknownSet::of(*map);
      if (const StopReason r = stop_rule.beforeIteration(unknown.size(), st.summary.iterations); r != StopReason::None)
        return r;
      IterationRecord rec;
      rec.iteration = st.summary.iterations;
      rec.between_ms = std::exchange(between_ms, 0.0);
      const StopReason reason = iterate(rec, unknown, obs);
      rec.stats_after = map->stats();
      accumulate(rec);
      if (obs) obs->onIteration(rec, *map);
      return reason;
    });
  }

  RunSummary finish(StopReason reason, ExplorationObserver* obs) {
    RunSummary summary = st.summary;
    summary.stop_reason = reason;
    summary.total_time_s += total.elapsedS();
    summary.final_stats = map->stats();
    if (obs) obs->onFinish(summary, *map);
    return summary;
  }

  void accumulate(IterationRecord& rec) {
    exploration::accumulate(st.summary, rec);
    rec.totals = st.summary;
  }

  /// One iteration of Fig. 1; returns the stop decision (None: go on). A RunError thrown by a
  /// stage ends the run with what was recorded so far; requestStop() drops the iteration.
  StopReason iterate(IterationRecord& rec, const map::UnknownSet& unknown, ExplorationObserver* obs) {
    const VectorX q_now = arm.joints();
    const Isometry3 T_now = robot.cameraPose(q_now);
    // One collision snapshot per iteration: the sampler's goal check and the planner agree. It
    // ends with the plan, before the move's frames.
    if (obs) obs->onStage(rec.iteration, "sample");
    Stopwatch sw;
    std::optional<const planning::CollisionChecker> snapshot(std::in_place, robot, *map, cfg.planning.collision);
    const planning::CollisionChecker& checker = *snapshot;
    const views::SamplingResult sampled = sample(rec, unknown, checker, q_now);
    rec.sample_ms = sw.elapsedMs();
    if (sampled.candidates.empty()) return StopReason::NoCandidates;
    checkStop();

    if (obs) obs->onStage(rec.iteration, "evaluate");
    sw.reset();
    // Ends before the move: with it go its unknown-voxel lists and the evaluators' scratch.
    std::optional<evaluation::EvaluationContext> ctx(context(unknown));
    const Evaluated ev = evaluate(sampled, *ctx, rankInputs(rec.iteration, T_now));
    const std::vector<std::size_t> order = rank(rec, sampled, ev, T_now, *ctx, checker, q_now);
    rec.eval_ms = sw.elapsedMs();
    if (const StopReason r = stop_rule.beforeMove(rec); r != StopReason::None) return r;
    checkStop();

    if (obs) obs->onStage(rec.iteration, "plan");
    sw.reset();
    planning::PlanResult plan = planBest(rec, order, checker, q_now);
    rec.plan_ms = sw.elapsedMs();
    snapshot.reset();
    if (!rec.chosen) return StopReason::AllPlansFailed;
    // The chosen view's voxel lists were dropped with the others': evaluate it again (same map,
    // same pose, a deterministic evaluator: the same list) for the learning and the records.
    sw.reset();
    rec.expected_voxels =
        std::move(evaluator->evaluate(*ctx, rec.candidates[*rec.chosen].candidate.T_W_C).expected_voxels);
    ctx.reset();
    rec.eval_ms += sw.elapsedMs();
    checkStop();

    if (obs) obs->onStage(rec.iteration, "move");
    if (!move(plan.interpolated, unknown.voxels, rec)) return armFault(rec);
    st.consecutive_arm_faults = 0;
    rec.missed_voxels = visibility.recordVisit(rec.expected_voxels, *map, st.last_view_W);
    for (const map::VoxelIndex& v : rec.expected_voxels)
      if (map->state(v) != map::VoxelState::Unknown) ++rec.expected_realized;
    return stop_rule.afterMove(rec);
  }

  ViewProposal propose(ProposalPath with_path) {
    proposed_best.reset();
    ViewProposal p;
    p.record.iteration = st.summary.iterations;
    const VectorX q_now = arm.joints();
    const map::UnknownSet unknown = map::UnknownSet::of(*map);
    const planning::CollisionChecker checker(robot, *map, cfg.planning.collision);
    const views::SamplingResult sampled = sample(p.record, unknown, checker, q_now);
    if (sampled.candidates.empty()) return p;
    const evaluation::EvaluationContext ctx = context(unknown);
    const Isometry3 T_now = robot.cameraPose(q_now);
    const Evaluated ev = evaluate(sampled, ctx, rankInputs(p.record.iteration, T_now));
    p.order = rank(p.record, sampled, ev, T_now, ctx, checker, q_now);
    p.done = p.order.empty() || stop_rule.stopValue(p.record) < cfg.stop.score_threshold;
    if (!p.order.empty()) proposed_best = p.record.candidates[p.order.front()].candidate.T_W_C;
    if (with_path == ProposalPath::Plan && !p.order.empty()) {
      planning::PlanResult plan = planBest(p.record, p.order, checker, q_now);
      if (p.record.chosen) p.path = std::move(plan.interpolated);
    }
    return p;
  }

  CaptureResult capture(CaptureKind kind, ExplorationObserver* obs) {
    CaptureResult c;
    const std::size_t unknown_before = map->stats().unknown;
    c.T_W_C = robot.cameraPose(arm.joints());
    if (!started) {
      const StopReason r = start(obs);
      if (r != StopReason::None)
        throw RunError(std::string("the first frame failed: ") + toString(r) +
                       (st.summary.error.empty() ? "" : ": " + st.summary.error));
    } else {
      // At the advised view, its prediction is taken on the map before the frame, as step() does.
      std::vector<map::VoxelIndex> expected;
      const bool advised = kind == CaptureKind::View && proposed_best &&
                           (proposed_best->translation() - c.T_W_C.translation()).norm() <= 0.5 * map->resolution() &&
                           Eigen::AngleAxisd(proposed_best->rotation().transpose() * c.T_W_C.rotation()).angle() <=
                               M_PI / 180;
      if (advised)
        expected = evaluator->evaluate(context(map::UnknownSet::of(*map)), c.T_W_C).expected_voxels;
      try {
        c.self_filtered_points = senseOnce().self_filtered;
      } catch (const SensorFailure& e) {
        throw RunError(e.what());
      }
      if (kind == CaptureKind::View) {
        c.pose_distance_m = (c.T_W_C.translation() - st.last_view_W).norm();
        st.last_view_W = c.T_W_C.translation();
        proposed_best.reset();
      }
      if (advised) {
        c.advised_view = true;
        c.missed_voxels = visibility.recordVisit(expected, *map, st.last_view_W);
      }
    }
    c.stats_after = map->stats();
    c.revealed = unknown_before - c.stats_after.unknown;  // a known voxel never becomes unknown again
    return c;
  }

  /// Rank (paper 3.6): the engine's scores always (the stop rule reads them), then the
  /// chooser's decision when a ChoiceHook is set: its utilities in place of the configured ones,
  /// and a view it placed, checked, evaluated and scored, tried first.
  std::vector<std::size_t> rank(IterationRecord& rec, const views::SamplingResult& sampled, const Evaluated& ev,
                                const Isometry3& T_now, const evaluation::EvaluationContext& ctx,
                                const planning::CollisionChecker& checker, const VectorX& q_now) {
    std::vector<std::size_t> order =
        rankCandidates(rec, sampled.candidates, ev.evals, ev.gains, rankInputs(rec.iteration, T_now), ev.exact);
    rec.coarse_agreed = ev.coarse_agreed;
    if (!choice_hook) return order;
    const int iteration = rec.iteration;
    const ChoiceContext context{iteration, *map, rec.candidates, ev.evals, [&](const Isometry3& T_W_C) {
                                  return checkPlacement(T_W_C, checker, q_now, iteration);
                                }};
    const Choice choice = choice_hook(context);
    const std::vector<double>& u = choice.utilities;
    if (!u.empty()) {
      if (u.size() != rec.candidates.size())
        throw InputError("", "ranking", "returned " + std::to_string(u.size()) + " utilities for " +
                                            std::to_string(rec.candidates.size()) + " candidates");
      for (std::size_t i = 0; i < u.size(); ++i) {
        if (!std::isfinite(u[i]))
          throw InputError("", "ranking", "utility of candidate " + std::to_string(i) + " is not finite");
        rec.candidates[i].utility = u[i];
      }
      std::iota(order.begin(), order.end(), 0);
      std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return u[a] > u[b]; });
    }
    if (choice.placed) {
      const PlacementCheck pc = checkPlacement(*choice.placed, checker, q_now, iteration);
      if (!pc.ok()) throw InputError("", "placed view", pc.reason);
      const views::Candidate placed{*choice.placed, pc.joints, -1};
      const evaluation::ViewEvaluation e = evaluator->evaluate(ctx, placed.T_W_C);
      Rng random = root.fork(kPlacementStream).fork(static_cast<std::uint64_t>(iteration)).fork(1);
      rec.candidates.push_back(scoreCandidate(placed, e, visibility.gain(e, placed.T_W_C.translation()),
                                              rankInputs(iteration, T_now), random));
      order.insert(order.begin(), rec.candidates.size() - 1);
    }
    return order;
  }

  /// ChoiceContext::check: the sampler's tests of a view, then the camera's voxel, IK and the arm.
  PlacementCheck checkPlacement(const Isometry3& T_W_C, const planning::CollisionChecker& checker,
                                const VectorX& q_now, int iteration) const {
    PlacementCheck out;
    const Vec3 p = T_W_C.translation();
    const auto num = [](double v) {
      char b[32];
      std::snprintf(b, sizeof b, "%.2f", v);
      return std::string(b);
    };
    // The camera's own voxel first: a pose inside a wall or in unseen space is refused as such,
    // whatever the arm could do.
    const map::VoxelIndex cam = map->filterGrid().indexOf(p);
    const map::VoxelState cam_state = map->filterGrid().contains(cam) ? map->state(cam) : map::VoxelState::Free;
    const auto space = [](map::VoxelState st) { return st == map::VoxelState::Occupied ? "occupied" : "unknown"; };
    Rng rng = root.fork(kPlacementStream).fork(static_cast<std::uint64_t>(iteration));
    const views::PoseCheck pc = views::checkViewPose(*map, robot, cfg.camera, q_now, cfg.sampling, T_W_C, rng,
                                                     [&checker](const VectorX& q) { return checker.isValid(q); });
    switch (pc.refusal) {
      case views::PoseRefusal::OutsideReach:
        out.reason = "outside the exploration workspace: the camera is " + num(pc.shoulder_distance_m) +
                     " m from the shoulder, views lie " + num(pc.reach_m.first) + " to " + num(pc.reach_m.second) +
                     " m from it (sampling.min_reach_m, max_reach_m)";
        return out;
      case views::PoseRefusal::OutOfHemisphere:
        out.reason = "outside the exploration workspace: behind the arm (sampling.front_hemisphere)";
        return out;
      case views::PoseRefusal::TooLow:
        out.reason = "outside the exploration workspace: below z = " + num(cfg.sampling.min_height_m) +
                     " m (sampling.min_height_m)";
        return out;
      default: break;
    }
    if (cfg.planning.collision.isObstacle(cam_state, map->explorationGrid().contains(cam))) {
      out.reason = std::string("camera in collision with ") + space(cam_state) + " space";
      return out;
    }
    switch (pc.refusal) {
      case views::PoseRefusal::Unreachable:
        out.reason = "no IK solution";
        return out;
      case views::PoseRefusal::GoalInCollision: {
        const std::optional<planning::CollisionInfo> hit = checker.firstCollision(pc.nearest_solution);
        out.reason = "arm in collision at the IK solution";
        if (hit) {
          out.reason += ": " + hit->describe();
          if (hit->voxel) out.reason += std::string(" (") + space(map->state(*hit->voxel)) + " space)";
        }
        return out;
      }
      default: break;
    }
    out.joints = pc.joints;
    return out;
  }

  /// What iteration `iteration` ranks its candidates with, from the camera pose T_now: one
  /// definition for step() and proposeViews(), so a proposal is ranked exactly as the step would
  /// (the ranking mode and, for scoring.type random, the iteration's own random stream).
  RankInputs rankInputs(int iteration, const Isometry3& T_now) const {
    return RankInputs{*scorer,
                      visibility,
                      st.inner_outer,
                      map->resolution(),
                      T_now.translation(),
                      cfg.scoring.travel_cost_per_m,
                      scoring::rankingOf(cfg.scoring),
                      root.fork(kRankingStream).fork(static_cast<std::uint64_t>(iteration)).seed(),
                      cfg.scoring.tour_size,
                      cfg.scoring.tour_min_ratio};
  }

  /// The arm stopped short: the frames it took on the way are in the map and the view counts as
  /// not visited. The next iteration plans from where the arm is; kArmFaultLimit in a row stop.
  StopReason armFault(IterationRecord& rec) {
    ++st.consecutive_arm_faults;
    spdlog::warn("iteration {}: {}", rec.iteration, rec.fault);
    return st.consecutive_arm_faults >= kArmFaultLimit ? StopReason::ArmFailure : StopReason::None;
  }

  /// Sample (paper 3.3, Eq. 1): clusters of the unknown voxels, then candidates whose goal passes
  /// the planner's own collision check, so that every candidate can be ranked and planned to.
  views::SamplingResult sample(IterationRecord& rec, const map::UnknownSet& unknown,
                               const planning::CollisionChecker& checker, const VectorX& q_now) {
    rec.clusters = map::clusterUnknown(unknown.voxels, map->explorationGrid());
    Rng sample_rng = root.fork(kSamplingStream).fork(static_cast<std::uint64_t>(rec.iteration));
    // The learnt quota rules size a cluster by what it can still give: each voxel weighs
    // miss_discount^misses (its prediction history from every direction), so a cluster of voxels
    // that visited views kept predicting and never revealed gets few candidates.
    std::vector<double> weights;
    if (views::quotaUsesLearntSizes(cfg.sampling.quota)) {
      weights.reserve(rec.clusters.size());
      for (const map::Cluster& c : rec.clusters) {
        double w = 0;
        for (const map::VoxelIndex& v : c.voxels) w += std::pow(cfg.learning.miss_discount, visibility.misses(v));
        weights.push_back(w);
      }
    }
    views::SamplingResult sampled =
        views::sampleViews(*map, unknown, rec.clusters, robot, cfg.camera, q_now, cfg.sampling, sample_rng,
                           [&checker](const VectorX& q) { return checker.isValid(q); }, weights);
    rec.sampling = sampled.stats;
    excludeVisited(sampled.candidates);
    return sampled;
  }

  /// sampling.exclude_visited_m: drops the candidates near a visited view (the sampling order of
  /// the others is kept, so the run stays seeded).
  void excludeVisited(std::vector<views::Candidate>& cs) const {
    const double d = cfg.sampling.exclude_visited_m;
    if (d <= 0) return;
    cs.erase(std::remove_if(cs.begin(), cs.end(),
                            [&](const views::Candidate& c) {
                              return std::any_of(st.visited_W.begin(), st.visited_W.end(), [&](const Vec3& v) {
                                return (c.T_W_C.translation() - v).norm() < d;
                              });
                            }),
             cs.end());
  }

  /// Every candidate's evaluation (counts and metric) and Eq. 2 gain (with the learnt weights).
  struct Evaluated {
    std::vector<evaluation::ViewEvaluation> evals;
    std::vector<scoring::Gain> gains;
    std::vector<std::uint8_t> exact;    // empty: every evaluation is exact (rankCandidates)
    std::optional<bool> coarse_agreed;  // evaluation.coarse_check
  };

  /// Evaluate (paper 3.5, Algorithm 1), every candidate in parallel. Each evaluation's voxel
  /// lists go as soon as its gain is taken: at 10 mm the lists of all ~2,700 candidates of an
  /// iteration held together were 1.1 GB, most of the run's peak memory (docs/BENCHMARKS.md).
  Evaluated evaluate(const views::SamplingResult& sampled, const evaluation::EvaluationContext& ctx,
                     const RankInputs& in) {
    const std::size_t n = sampled.candidates.size();
    const std::size_t k = static_cast<std::size_t>(std::max(cfg.evaluation.coarse_top_k, cfg.scoring.tour_size));
    if (!cfg.evaluation.coarseToFine() || in.ranking != scoring::Ranking::Score || n <= k) return evaluateExactly(sampled, ctx);
    // Brought up to date with the tiles changed since the last iteration's evaluation.
    if (!coarse_summary) coarse_summary.emplace(*map, cfg.evaluation.coarse_factor);
    coarse_summary->update(*map);
    const Evaluated coarse = evaluateCoarsely(sampled, ctx.coarsened(*coarse_summary));
    IterationRecord scratch;
    const std::vector<std::size_t> coarse_order = rankCandidates(scratch, sampled.candidates, coarse.evals, coarse.gains, in);
    Evaluated out = coarse;
    out.exact.assign(n, 0);
    const std::vector<std::size_t> top(coarse_order.begin(), coarse_order.begin() + static_cast<std::ptrdiff_t>(k));
    parallelFor(k, cfg.evaluation.threads, [&](std::size_t j) {
      std::tie(out.evals[top[j]], out.gains[top[j]]) = evaluateExactly(sampled.candidates[top[j]].T_W_C, ctx);
      out.exact[top[j]] = 1;
    });
    if (cfg.evaluation.coarse_check) {
      const Evaluated full = evaluateExactly(sampled, ctx);
      IterationRecord a, b;
      out.coarse_agreed = rankCandidates(a, sampled.candidates, full.evals, full.gains, in).front() ==
                          rankCandidates(b, sampled.candidates, out.evals, out.gains, in, out.exact).front();
    }
    return out;
  }

  /// One candidate on the map itself: its counts (the voxel lists dropped) and its gain with the
  /// learnt weights.
  std::pair<evaluation::ViewEvaluation, scoring::Gain> evaluateExactly(const Isometry3& T_W_C,
                                                                      const evaluation::EvaluationContext& ctx) const {
    evaluation::ViewEvaluation e = evaluator->evaluate(ctx, T_W_C);
    const scoring::Gain g = visibility.gain(e, T_W_C.translation());
    // Swapped with empty vectors: `= {}` would clear them and keep their capacity.
    std::vector<map::VoxelIndex>().swap(e.expected_voxels);
    std::vector<std::uint8_t>().swap(e.expected_posterior);
    std::vector<map::VoxelIndex>().swap(e.registered_by_target);
    return {std::move(e), g};
  }

  Evaluated evaluateExactly(const views::SamplingResult& sampled, const evaluation::EvaluationContext& ctx) const {
    const std::size_t n = sampled.candidates.size();
    Evaluated out;
    out.evals.resize(n);
    out.gains.resize(n);
    parallelFor(n, cfg.evaluation.threads, [&](std::size_t i) {
      std::tie(out.evals[i], out.gains[i]) = evaluateExactly(sampled.candidates[i].T_W_C, ctx);
    });
    return out;
  }

  /// Every candidate on the coarse map (EvaluationContext::coarsened): the counts are the map's
  /// unknown voxels in the coarse cells registered, each weighted 1 (the learnt weights are per
  /// voxel; the top k evaluated again exactly have them).
  Evaluated evaluateCoarsely(const views::SamplingResult& sampled, const evaluation::EvaluationContext& coarse) const {
    const std::size_t n = sampled.candidates.size();
    Evaluated out;
    out.evals.resize(n);
    out.gains.resize(n);
    parallelFor(n, cfg.evaluation.threads, [&](std::size_t i) {
      const evaluation::ViewEvaluation e = evaluator->evaluate(coarse, sampled.candidates[i].T_W_C);
      evaluation::ViewEvaluation& est = out.evals[i];
      for (std::size_t j = 0; j < e.expected_voxels.size(); ++j)
        (e.expected_posterior[j] ? est.n_posterior : est.n_first) += coarse.fineUnknown(e.expected_voxels[j]);
      est.ray_steps = e.ray_steps;
      est.rays_cast = e.rays_cast;
      est.frustum_voxels = e.frustum_voxels;
      out.gains[i] = scoring::countGain(est);
    });
    return out;
  }

  /// Plan to the best, then the next best (paper Fig. 1), up to max_plan_attempts; sets
  /// rec.chosen on success. When the frames of the last move made the arm's own configuration
  /// invalid in the new map (typically the floor outside the exploration volume, first seen within
  /// a link's padding), the plan starts with a retreat back along the last path (retreatPath).
  planning::PlanResult planBest(IterationRecord& rec, const std::vector<std::size_t>& order,
                                const planning::CollisionChecker& checker, const VectorX& q_now) const {
    const std::vector<VectorX> retreat =
        retreatPath(st.last_path, q_now, [&checker](const VectorX& q) { return checker.isValid(q); });
    const VectorX& q_from = retreat.empty() ? q_now : retreat.back();
    planning::PlanResult plan;
    planning::PlanningSession session(planner, checker);  // set up once for this snapshot's attempts
    const int attempts = std::min<int>(cfg.stop.max_plan_attempts, static_cast<int>(order.size()));
    for (int k = 0; k < attempts; ++k) {
      const std::size_t ci = order[static_cast<std::size_t>(k)];
      const std::uint64_t plan_seed =
          root.fork(kPlanningStream).fork(static_cast<std::uint64_t>(rec.iteration) * 1000 + k).seed();
      plan = session.plan(q_from, rec.candidates[ci].candidate.joints, plan_seed);
      ++rec.plan_attempts;
      rec.candidates[ci].plan_status = plan.status;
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

  /// Move while sensing (paper 4.1, SensingSchedule), then the voxels this revealed. Returns false
  /// when the arm stopped short (rec.fault says where); what it did travel is still recorded.
  bool move(const std::vector<VectorX>& path, const std::vector<map::VoxelIndex>& unknown_before,
            IterationRecord& rec) {
    Stopwatch sw;
    double integrate_ms = 0, capture_ms = 0;
    const Isometry3 T_first = robot.cameraPose(path.front());
    SensingSchedule schedule(cfg.sensing, T_first);
    rec.joint_path = path;
    rec.camera_path.reserve(path.size());
    PathMeter meter(rec, path.front(), T_first);
    auto at_waypoint = [&](std::size_t i) {
      const Isometry3 T = robot.cameraPose(path[i]);
      if (i > 0) meter.add(path[i], T);
      if (schedule.due(T, i + 1 == path.size())) {
        const SenseTimes t = senseOnce();
        capture_ms += t.capture_ms;
        integrate_ms += t.integrate_ms;
        rec.self_filtered_points += t.self_filtered;
        rec.no_return_missed_voxels += t.no_return_missed;
        rec.sensing_poses.push_back(T);
        schedule.sensed(T);
      }
    };
    const ExecutionResult exec = arm.followPath(path, at_waypoint);
    rec.integrate_ms = integrate_ms;
    rec.capture_ms = capture_ms;
    rec.move_ms = sw.elapsedMs() - integrate_ms - capture_ms;
    st.last_path = path;
    if (!exec.completed) {
      st.last_path.resize(std::min(path.size(), exec.reached + 1));  // what the arm did travel
      rec.joint_path = st.last_path;
      rec.fault = "arm stopped at waypoint " + std::to_string(exec.reached) + " of " +
                  std::to_string(path.size() - 1) + ": " + exec.message + "; replanning from there";
      return false;
    }
    rec.visited = true;
    rec.arm_deviation_rad = (arm.joints() - path.back()).cwiseAbs().maxCoeff();
    const Vec3 view_W = robot.cameraPose(path.back()).translation();
    rec.pose_distance_m = (view_W - st.last_view_W).norm();
    st.last_view_W = view_W;
    if (cfg.sampling.exclude_visited_m > 0) st.visited_W.push_back(view_W);
    for (const auto& idx : unknown_before)
      if (map->state(idx) != map::VoxelState::Unknown) rec.realized_voxels.push_back(idx);
    return true;
  }

  LoopState state() const {
    LoopState s = st;
    s.summary.total_time_s += total.elapsedS();
    s.revealed = stop_rule.revealed();
    s.outcomes = stop_rule.outcomes();
    s.misses = visibility.missDirections();
    s.no_return_misses = visibility.noReturnDirections();
    if (no_return_space) s.no_return_space = no_return_space->indices();
    return s;
  }

  void resume(LoopState s, std::unique_ptr<map::OccupancyMap> m) {
    if (!m) throw InputError("resume: no map");
    if (m->resolution() != map->resolution() || !(m->explorationGrid().min_index == map->explorationGrid().min_index) ||
        !(m->explorationGrid().dims == map->explorationGrid().dims))
      throw InputError("resume: the saved map's resolution or exploration volume differs from the run's config");
    started = true;
    total.reset();
    map = std::move(m);
    visibility.restoreMisses(std::move(s.misses), std::move(s.no_return_misses));
    if (no_return_space) no_return_space->restore(s.no_return_space);
    else if (!s.no_return_space.empty())
      throw InputError("resume: the checkpoint holds a no-return space, but this config does not predict returns "
                       "(learning.no_return_space)");
    stop_rule.restoreRevealed(std::move(s.revealed));
    stop_rule.restoreOutcomes(std::move(s.outcomes));
    st = std::move(s);
    st.misses.clear();
    st.no_return_misses.clear();
    st.no_return_space.clear();
    st.revealed.clear();
    st.outcomes.clear();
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

RunSummary Explorer::run(ExplorationObserver* observer, const std::function<void()>& between_iterations) {
  StopReason reason = impl_->started ? StopReason::None : start(observer);
  while (reason == StopReason::None) {
    if (between_iterations) {
      Stopwatch sw;
      between_iterations();
      impl_->between_ms = sw.elapsedMs();
    }
    reason = step(observer);
  }
  return finish(reason, observer);
}

StopReason Explorer::start(ExplorationObserver* observer) { return impl_->start(observer); }
StopReason Explorer::step(ExplorationObserver* observer) { return impl_->step(observer); }
RunSummary Explorer::finish(StopReason reason, ExplorationObserver* observer) {
  return impl_->finish(reason, observer);
}
ViewProposal Explorer::proposeViews(ProposalPath path) { return impl_->propose(path); }
CaptureResult Explorer::capture(CaptureKind kind, ExplorationObserver* observer) {
  return impl_->capture(kind, observer);
}
void Explorer::setRankingHook(RankingHook hook) {
  if (!hook) return setChoiceHook({});
  setChoiceHook([hook = std::move(hook)](const ChoiceContext& c) { return Choice{hook(c.map, c.candidates, c.evals), {}}; });
}
void Explorer::setChoiceHook(ChoiceHook hook) { impl_->choice_hook = std::move(hook); }
void Explorer::requestStop() noexcept { impl_->stop_requested.store(true, std::memory_order_relaxed); }
LoopState Explorer::state() const { return impl_->state(); }
void Explorer::resume(LoopState state, std::unique_ptr<map::OccupancyMap> map) {
  impl_->resume(std::move(state), std::move(map));
}

const map::OccupancyMap& Explorer::map() const { return *impl_->map; }

}  // namespace nbv::exploration

#include "nbv/exploration/explorer.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_set>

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

struct Explorer::Impl {
  ExplorationConfig cfg;
  const robot::RobotModel& robot;
  CameraInterface& camera;
  ArmInterface& arm;
  std::unique_ptr<map::OccupancyMap> map;
  std::unique_ptr<evaluation::ViewEvaluator> evaluator;
  planning::MotionPlanner planner;
  map::InnerOuterVolume inner_outer;
  Rng root;

  Impl(ExplorationConfig c, const robot::RobotModel& r, const Aabb& volume, CameraInterface& cam,
       ArmInterface& a)
      : cfg(std::move(c)),
        robot(r),
        camera(cam),
        arm(a),
        map(map::makeOccupancyMap(cfg.map, volume)),
        evaluator(evaluation::makeEvaluator(cfg.evaluation, cfg.camera)),
        planner(r, cfg.planning),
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
    int iteration = 0;
    auto finish = [&](StopReason reason, std::string error = {}) {
      summary.stop_reason = reason;
      summary.error = std::move(error);
      summary.iterations = iteration;
      summary.total_time_s = total.elapsedS();
      summary.final_stats = map->stats();
      if (obs) obs->onFinish(summary, *map);
      return summary;
    };

    try {
      senseOnce();
      // Eq. 2's denominator is fixed for the run (paper 3.6: "computed before the exploration
      // begins"). Before any frame every voxel is inner, which would make the normalisation
      // ignore the outer weight altogether, so it is taken after the first frame at the start
      // pose, the state the first decision is made in.
      inner_outer = map::computeInnerOuter(*map);
      if (obs) obs->onStart(*map, robot.cameraPose(arm.joints()));

      std::vector<std::size_t> revealed;  // realised voxels per iteration, for the stall rule
      for (; iteration < cfg.stop.max_iterations; ++iteration) {
        IterationRecord rec;
        rec.iteration = iteration;
        std::vector<map::VoxelIndex> unknown = map->unknownVoxels();
        if (unknown.empty()) return finish(StopReason::NoUnknownVoxels);

        // Sample (paper 3.3).
        if (obs) obs->onStage(iteration, "sample");
        Stopwatch sw;
        rec.clusters = map::clusterUnknown(unknown, map->explorationGrid());
        const VectorX q_now = arm.joints();
        Rng sample_rng = root.fork(kSamplingStream).fork(static_cast<std::uint64_t>(iteration));
        views::SamplingResult sampled =
            views::sampleViews(*map, rec.clusters, robot, cfg.camera, q_now, cfg.sampling, sample_rng);
        rec.sampling = sampled.stats;
        rec.sample_ms = sw.elapsedMs();
        if (sampled.candidates.empty()) {
          rec.stats_after = map->stats();
          if (obs) obs->onIteration(rec, *map);
          ++iteration;
          return finish(StopReason::NoCandidates);
        }

        // Evaluate and score (paper 3.5, 3.6).
        if (obs) obs->onStage(iteration, "evaluate");
        sw.reset();
        std::vector<Isometry3> poses;
        poses.reserve(sampled.candidates.size());
        for (const auto& c : sampled.candidates) poses.push_back(c.T_W_C);
        const evaluation::EvaluationContext ctx(*map);
        std::vector<evaluation::ViewEvaluation> evals =
            evaluation::evaluateAll(*evaluator, ctx, poses, cfg.evaluation.threads);
        rec.candidates.resize(evals.size());
        for (std::size_t i = 0; i < evals.size(); ++i) {
          rec.candidates[i].candidate = sampled.candidates[i];
          rec.candidates[i].n_first = evals[i].n_first;
          rec.candidates[i].n_posterior = evals[i].n_posterior;
          rec.candidates[i].score = scoring::score(evals[i], inner_outer, map->resolution(), cfg.scoring);
        }
        rec.eval_ms = sw.elapsedMs();
        std::vector<std::size_t> order(rec.candidates.size());
        std::iota(order.begin(), order.end(), 0);
        std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
          return rec.candidates[a].score > rec.candidates[b].score;
        });
        rec.best_score = rec.candidates[order.front()].score;

        // Plan to the best, then the next best (paper Fig. 1). A goal the planner's own collision
        // check rejects can never be planned to, so it is ruled out first (microseconds each)
        // instead of spending a planning attempt on it.
        if (obs) obs->onStage(iteration, "plan");
        sw.reset();
        const planning::CollisionChecker checker(robot, *map, cfg.planning.collision);
        std::vector<std::size_t> feasible;
        for (std::size_t ci : order) {
          if (checker.isValid(rec.candidates[ci].candidate.joints)) feasible.push_back(ci);
          else rec.candidates[ci].plan_status = "goal_in_collision";
        }
        rec.goals_in_collision = order.size() - feasible.size();
        planning::PlanResult plan;
        const int attempts = std::min<int>(cfg.stop.max_plan_attempts, static_cast<int>(feasible.size()));
        for (int k = 0; k < attempts; ++k) {
          const std::size_t ci = feasible[static_cast<std::size_t>(k)];
          const std::uint64_t plan_seed =
              root.fork(kPlanningStream).fork(static_cast<std::uint64_t>(iteration) * 1000 + k).seed();
          plan = planner.plan(checker, q_now, rec.candidates[ci].candidate.joints, plan_seed);
          ++rec.plan_attempts;
          rec.candidates[ci].plan_status = planning::toString(plan.status);
          if (plan.status == planning::PlanStatus::Success) {
            rec.chosen = ci;
            break;
          }
          ++rec.plan_failures;
          spdlog::debug("iteration {}: plan to candidate {} failed: {} {}", iteration, ci,
                        planning::toString(plan.status), plan.message);
        }
        rec.plan_ms = sw.elapsedMs();
        summary.planning_failures += rec.plan_failures;
        if (!rec.chosen) {
          rec.stats_after = map->stats();
          if (obs) obs->onIteration(rec, *map);
          ++iteration;
          return finish(StopReason::AllPlansFailed);
        }
        rec.expected_voxels = std::move(evals[*rec.chosen].expected_voxels);

        // Move while sensing (paper 4.1), then sense at the goal.
        if (obs) obs->onStage(iteration, "move");
        move(plan.interpolated, unknown, rec);
        summary.camera_distance_m += rec.camera_distance_m;
        summary.joint_distance_rad += rec.joint_distance_rad;
        summary.camera_rotation_rad += rec.camera_rotation_rad;
        rec.stats_after = map->stats();
        if (obs) obs->onIteration(rec, *map);

        if (rec.best_score < cfg.stop.score_threshold) {
          ++iteration;
          return finish(StopReason::ScoreBelowThreshold);
        }
        revealed.push_back(rec.realized_voxels.size());
        const auto n = static_cast<std::size_t>(cfg.stop.stall_iterations);
        if (n > 0 && revealed.size() >= n) {
          const std::size_t recent = std::accumulate(revealed.end() - static_cast<std::ptrdiff_t>(n), revealed.end(), std::size_t{0});
          if (double(recent) < cfg.stop.stall_fraction * double(map->explorationGrid().count())) {
            ++iteration;
            return finish(StopReason::NoProgress);
          }
        }
      }
      return finish(StopReason::MaxIterations);
    } catch (const InputError&) {
      throw;
    } catch (const std::exception& e) {
      spdlog::error("exploration failed in iteration {}: {}", iteration, e.what());
      return finish(StopReason::Error, e.what());
    }
  }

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
        rec.camera_distance_m += (T.translation() - prev.translation()).norm();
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
    rec.integrate_ms = integrate_ms;
    rec.move_ms = sw.elapsedMs() - integrate_ms;
    for (const auto& idx : unknown_before)
      if (map->state(idx) != map::VoxelState::Unknown) rec.realized_voxels.push_back(idx);
  }
};

Explorer::Explorer(ExplorationConfig config, const robot::RobotModel& robot, const Aabb& exploration_volume,
                   CameraInterface& camera, ArmInterface& arm)
    : impl_(std::make_unique<Impl>(std::move(config), robot, exploration_volume, camera, arm)) {}

Explorer::~Explorer() = default;

RunSummary Explorer::run(ExplorationObserver* observer) { return impl_->run(observer); }

const map::OccupancyMap& Explorer::map() const { return *impl_->map; }

}  // namespace nbv::exploration

#include "nbv/planning/motion_planner.hpp"

#include <spdlog/spdlog.h>

#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateSampler.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include "nbv/core/error.hpp"
#include "nbv/core/rng.hpp"

namespace nbv::planning {

namespace ob = ompl::base;
namespace og = ompl::geometric;

void PlannerConfig::validate(const std::string& where) const {
  auto bad = [&](const std::string& key, double v, const std::string& what) {
    std::ostringstream s;
    s << what << ", got " << v;
    throw InputError(where, key, s.str());
  };
  if (!(time_limit_s > 0) || !std::isfinite(time_limit_s)) bad("time_limit_s", time_limit_s, "must be > 0");
  if (!(range_rad >= 0) || !std::isfinite(range_rad)) bad("range_rad", range_rad, "must be >= 0 (0 = OMPL default)");
  if (!(validity_resolution > 0 && validity_resolution <= 1))
    bad("validity_resolution", validity_resolution, "must be in (0, 1]");
  if (!(interpolation_step_rad > 0) || !std::isfinite(interpolation_step_rad))
    bad("interpolation_step_rad", interpolation_step_rad, "must be > 0");
  collision.validate(where);
}

PlannerConfig loadPlannerConfig(const YamlReader& r) {
  r.rejectUnknownKeys({"time_limit_s", "range_rad", "validity_resolution", "interpolation_step_rad", "simplify",
                       "padding_m", "unknown_is_obstacle", "backend", "self_padding_m", "mounting_plane"});
  PlannerConfig c;
  c.time_limit_s = r.get("time_limit_s", c.time_limit_s);
  c.range_rad = r.get("range_rad", c.range_rad);
  c.validity_resolution = r.get("validity_resolution", c.validity_resolution);
  c.interpolation_step_rad = r.get("interpolation_step_rad", c.interpolation_step_rad);
  c.simplify = r.get("simplify", c.simplify);
  c.collision.padding_m = r.get("padding_m", c.collision.padding_m);
  c.collision.unknown_is_obstacle = r.get("unknown_is_obstacle", c.collision.unknown_is_obstacle);
  c.collision.backend = r.get("backend", c.collision.backend);
  c.collision.self_padding_m = r.get("self_padding_m", c.collision.self_padding_m);
  c.collision.mounting_plane = r.get("mounting_plane", c.collision.mounting_plane);
  c.validate(r.file() + ": " + (r.path().empty() ? std::string("planning") : r.path()));
  return c;
}

const char* toString(PlanStatus s) {
  switch (s) {
    case PlanStatus::Success: return "success";
    case PlanStatus::InvalidStart: return "invalid_start";
    case PlanStatus::InvalidGoal: return "invalid_goal";
    case PlanStatus::Timeout: return "timeout";
    case PlanStatus::Approximate: return "approximate";
    case PlanStatus::Failed: return "failed";
  }
  return "unknown";
}

namespace {

/// OMPL's console output goes to spdlog: errors as warnings, everything else at debug level,
/// so planning failures (which we report as statuses) do not flood the terminal.
class SpdlogOutputHandler : public ompl::msg::OutputHandler {
 public:
  void log(const std::string& text, ompl::msg::LogLevel level, const char*, int) override {
    if (level >= ompl::msg::LOG_ERROR) spdlog::warn("ompl: {}", text);
    else spdlog::debug("ompl: {}", text);
  }
};

/// OMPL's global seed can be set only once per process and before the first RNG exists. It seeds
/// only the RNGs we do not control (GNAT's pivot choice, which does not change its exact
/// nearest-neighbour answers); everything that decides the path is seeded per plan below.
constexpr std::uint_fast32_t kOmplGlobalSeed = 20200504;

void initOmplOnce() {
  static std::once_flag once;
  static SpdlogOutputHandler handler;
  std::call_once(once, [] {
    ompl::RNG::setSeed(kOmplGlobalSeed);
    ompl::msg::useOutputHandler(&handler);
  });
}

/// Uniform (and near/Gaussian) joint-space samples from an nbv::Rng, so that a plan depends only
/// on its own seed and not on the plans run before it in this process.
class SeededSampler : public ob::StateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint64_t seed) : ob::StateSampler(space), rng_(seed) {
    const auto& b = space->as<ob::RealVectorStateSpace>()->getBounds();
    low_ = b.low;
    high_ = b.high;
  }
  void sampleUniform(ob::State* state) override {
    double* v = state->as<ob::RealVectorStateSpace::StateType>()->values;
    for (std::size_t i = 0; i < low_.size(); ++i) v[i] = rng_.uniform(low_[i], high_[i]);
  }
  void sampleUniformNear(ob::State* state, const ob::State* near, double distance) override {
    double* v = state->as<ob::RealVectorStateSpace::StateType>()->values;
    const double* n = near->as<ob::RealVectorStateSpace::StateType>()->values;
    for (std::size_t i = 0; i < low_.size(); ++i)
      v[i] = rng_.uniform(std::max(low_[i], n[i] - distance), std::min(high_[i], n[i] + distance));
  }
  void sampleGaussian(ob::State* state, const ob::State* mean, double stdDev) override {
    double* v = state->as<ob::RealVectorStateSpace::StateType>()->values;
    const double* m = mean->as<ob::RealVectorStateSpace::StateType>()->values;
    for (std::size_t i = 0; i < low_.size(); ++i)
      v[i] = std::clamp(rng_.normal(m[i], stdDev), low_[i], high_[i]);
  }

 private:
  Rng rng_;
  std::vector<double> low_, high_;
};

/// RRT-Connect and the path simplifier each own an ompl::RNG; pin them to the plan's seed.
class SeededRRTConnect : public og::RRTConnect {
 public:
  SeededRRTConnect(const ob::SpaceInformationPtr& si, std::uint_fast32_t seed) : og::RRTConnect(si) {
    rng_.setLocalSeed(seed);
  }
};
class SeededPathSimplifier : public og::PathSimplifier {
 public:
  SeededPathSimplifier(const ob::SpaceInformationPtr& si, std::uint_fast32_t seed) : og::PathSimplifier(si) {
    rng_.setLocalSeed(seed);
  }
};

/// Number of equal sub-steps of the segment a -> b so that no joint moves more than step_rad and
/// the L2 step is at most max_l2_rad. The same function decides the states OMPL's motion checks
/// visit and the states of the final dense path, so a path OMPL accepted passes the final check.
int segmentSteps(const double* a, const double* b, int dof, double step_rad, double max_l2_rad) {
  double max_abs = 0, l2 = 0;
  for (int i = 0; i < dof; ++i) {
    const double d = std::abs(b[i] - a[i]);
    max_abs = std::max(max_abs, d);
    l2 += d * d;
  }
  const double n = std::max(std::ceil(max_abs / step_rad - 1e-9), std::ceil(std::sqrt(l2) / max_l2_rad - 1e-9));
  return std::max(1, static_cast<int>(n));
}

/// Sub-state k of n on the segment a -> b (exactly b at k = n).
void segmentState(const double* a, const double* b, int dof, int k, int n, double* out) {
  if (k == n) {
    std::copy(b, b + dof, out);
    return;
  }
  const double t = static_cast<double>(k) / n;
  for (int i = 0; i < dof; ++i) out[i] = a[i] + t * (b[i] - a[i]);
}

/// OMPL motion checks on the states of our dense interpolation (see segmentSteps). Like OMPL's
/// DiscreteMotionValidator, the first state is assumed valid.
class DenseMotionValidator : public ob::MotionValidator {
 public:
  DenseMotionValidator(ob::SpaceInformation* si, const CollisionChecker& checker, int dof, double step_rad,
                       double max_l2_rad)
      : ob::MotionValidator(si), checker_(checker), dof_(dof), step_(step_rad), max_l2_(max_l2_rad) {}

  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    std::pair<ob::State*, double> unused(nullptr, 0.0);
    return checkMotion(s1, s2, unused);
  }

  bool checkMotion(const ob::State* s1, const ob::State* s2, std::pair<ob::State*, double>& last_valid) const override {
    const double* a = s1->as<ob::RealVectorStateSpace::StateType>()->values;
    const double* b = s2->as<ob::RealVectorStateSpace::StateType>()->values;
    const int n = segmentSteps(a, b, dof_, step_, max_l2_);
    VectorX q(dof_);
    for (int k = 1; k <= n; ++k) {
      segmentState(a, b, dof_, k, n, q.data());
      if (!checker_.isValid(q)) {
        last_valid.second = static_cast<double>(k - 1) / n;
        if (last_valid.first) {
          double* out = last_valid.first->as<ob::RealVectorStateSpace::StateType>()->values;
          segmentState(a, b, dof_, k - 1, n, out);
        }
        ++invalid_;
        return false;
      }
    }
    ++valid_;
    return true;
  }

 private:
  const CollisionChecker& checker_;
  int dof_;
  double step_, max_l2_;
};

VectorX toVector(const ob::State* s, int dof) {
  const double* v = s->as<ob::RealVectorStateSpace::StateType>()->values;
  return Eigen::Map<const VectorX>(v, dof);
}

std::string formatQ(const VectorX& q) {
  std::ostringstream s;
  s.precision(4);
  s << "[";
  for (Eigen::Index i = 0; i < q.size(); ++i) s << (i ? ", " : "") << q[i];
  s << "]";
  return s.str();
}

}  // namespace

MotionPlanner::MotionPlanner(const robot::RobotModel& robot, PlannerConfig config)
    : robot_(&robot), config_(std::move(config)) {
  config_.validate("planning");
}

PlanResult MotionPlanner::plan(const map::OccupancyMap& map, const VectorX& start, const VectorX& goal,
                               std::uint64_t seed) const {
  const auto t0 = std::chrono::steady_clock::now();
  const CollisionChecker checker(*robot_, map, config_.collision);
  PlanResult r = plan(checker, start, goal, seed);
  r.planning_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

PlanResult MotionPlanner::plan(const CollisionChecker& checker, const VectorX& start, const VectorX& goal,
                               std::uint64_t seed) const {
  const auto t0 = std::chrono::steady_clock::now();
  const int dof = robot_->dof();
  if (start.size() != dof || goal.size() != dof)
    throw std::invalid_argument("MotionPlanner::plan: start/goal sizes " + std::to_string(start.size()) + "/" +
                                std::to_string(goal.size()) + " differ from the robot's " + std::to_string(dof) +
                                " joints");
  PlanResult r;
  auto finish = [&](PlanStatus status, std::string message) {
    r.status = status;
    r.message = std::move(message);
    r.planning_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (status != PlanStatus::Success) {
      r.waypoints.clear();
      r.interpolated.clear();
    }
    return r;
  };
  if (auto c = checker.firstCollision(start)) return finish(PlanStatus::InvalidStart, "start " + formatQ(start) + ": " + c->describe());
  if (auto c = checker.firstCollision(goal)) return finish(PlanStatus::InvalidGoal, "goal " + formatQ(goal) + ": " + c->describe());

  initOmplOnce();
  // Every random draw of this plan derives from `seed`: samplers are numbered in the (deterministic)
  // order OMPL allocates them.
  const Rng base_rng(seed);
  const auto seed32 = static_cast<std::uint_fast32_t>(Rng::splitmix64(seed) & 0xffffffffu);

  auto space = std::make_shared<ob::RealVectorStateSpace>(static_cast<unsigned>(dof));
  ob::RealVectorBounds bounds(static_cast<unsigned>(dof));
  for (int i = 0; i < dof; ++i) {
    bounds.setLow(static_cast<unsigned>(i), robot_->lowerLimits()[i]);
    bounds.setHigh(static_cast<unsigned>(i), robot_->upperLimits()[i]);
  }
  space->setBounds(bounds);
  space->setLongestValidSegmentFraction(config_.validity_resolution);
  auto sampler_count = std::make_shared<std::atomic<std::uint64_t>>(0);
  space->setStateSamplerAllocator([base_rng, sampler_count](const ob::StateSpace* s) -> ob::StateSamplerPtr {
    return std::make_shared<SeededSampler>(s, base_rng.fork((*sampler_count)++).seed());
  });

  double extent2 = 0;
  for (int i = 0; i < dof; ++i) extent2 += std::pow(robot_->upperLimits()[i] - robot_->lowerLimits()[i], 2);
  const double max_l2 = config_.validity_resolution * std::sqrt(extent2);
  const double step = config_.interpolation_step_rad;

  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker([&checker, dof](const ob::State* s) { return checker.isValid(toVector(s, dof)); });
  si->setMotionValidator(std::make_shared<DenseMotionValidator>(si.get(), checker, dof, step, max_l2));
  si->setup();

  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  ob::ScopedState<ob::RealVectorStateSpace> s_start(space), s_goal(space);
  for (int i = 0; i < dof; ++i) {
    s_start[static_cast<unsigned>(i)] = start[i];
    s_goal[static_cast<unsigned>(i)] = goal[i];
  }
  pdef->setStartAndGoalStates(s_start, s_goal);

  auto planner = std::make_shared<SeededRRTConnect>(si, seed32);
  if (config_.range_rad > 0) planner->setRange(config_.range_rad);
  planner->setProblemDefinition(pdef);
  planner->setup();
  const ob::PlannerStatus status = planner->solve(ob::timedPlannerTerminationCondition(config_.time_limit_s));

  switch (ob::PlannerStatus::StatusType(status)) {
    case ob::PlannerStatus::EXACT_SOLUTION:
      break;
    case ob::PlannerStatus::APPROXIMATE_SOLUTION:
      return finish(PlanStatus::Approximate, "only an approximate solution within " +
                                                 std::to_string(config_.time_limit_s) + " s (discarded)");
    case ob::PlannerStatus::TIMEOUT:
      return finish(PlanStatus::Timeout, "no solution within " + std::to_string(config_.time_limit_s) + " s");
    case ob::PlannerStatus::INVALID_START:
      return finish(PlanStatus::InvalidStart, "OMPL rejected the start state");
    case ob::PlannerStatus::INVALID_GOAL:
      return finish(PlanStatus::InvalidGoal, "OMPL rejected the goal state");
    default:
      return finish(PlanStatus::Failed, std::string("OMPL: ") + status.asString());
  }
  if (!pdef->hasExactSolution()) return finish(PlanStatus::Failed, "OMPL reported a solution but holds none");

  og::PathGeometric path(*pdef->getSolutionPath()->as<og::PathGeometric>());
  if (config_.simplify && path.getStateCount() > 2) {
    SeededPathSimplifier simplifier(si, seed32 ^ 0x5bd1e995u);
    simplifier.simplifyMax(path);
  }
  for (std::size_t i = 0; i < path.getStateCount(); ++i) r.waypoints.push_back(toVector(path.getState(i), dof));
  // The simplifier keeps the endpoints, but pin them exactly to the request.
  r.waypoints.front() = start;
  r.waypoints.back() = goal;

  // Dense interpolation on exactly the states the motion checks visited (segmentSteps). OMPL's
  // PathGeometric::interpolate spreads a state count by L2 length, which bounds the per-joint
  // step only on average; the per-joint bound is what the executor and the final check rely on.
  r.interpolated.push_back(r.waypoints.front());
  for (std::size_t i = 0; i + 1 < r.waypoints.size(); ++i) {
    const double* a = r.waypoints[i].data();
    const double* b = r.waypoints[i + 1].data();
    const int n = segmentSteps(a, b, dof, step, max_l2);
    for (int k = 1; k <= n; ++k) {
      VectorX q(dof);
      segmentState(a, b, dof, k, n, q.data());
      r.interpolated.push_back(std::move(q));
    }
  }
  // Defensive: by construction every state below passed a motion check already.
  for (std::size_t i = 0; i < r.interpolated.size(); ++i) {
    if (auto c = checker.firstCollision(r.interpolated[i])) {
      return finish(PlanStatus::Failed, "interpolated state " + std::to_string(i) + "/" +
                                            std::to_string(r.interpolated.size()) + " " +
                                            formatQ(r.interpolated[i]) + ": " + c->describe());
    }
  }
  std::ostringstream msg;
  msg << r.waypoints.size() << " waypoints, " << r.interpolated.size() << " interpolated states";
  return finish(PlanStatus::Success, msg.str());
}

}  // namespace nbv::planning

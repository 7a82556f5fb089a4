#include "nbv/planning/motion_planner.hpp"

#include <spdlog/spdlog.h>

#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateSampler.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/samplers/InformedStateSampler.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "nbv/core/error.hpp"
#include "nbv/core/rng.hpp"

namespace nbv::planning {

namespace ob = ompl::base;
namespace og = ompl::geometric;

const char* toString(PlanStatus s) {
  switch (s) {
    case PlanStatus::Success: return "success";
    case PlanStatus::InvalidStart: return "invalid_start";
    case PlanStatus::InvalidGoal: return "invalid_goal";
    case PlanStatus::Timeout: return "timeout";
    case PlanStatus::Approximate: return "approximate";
    case PlanStatus::Failed: return "failed";
    case PlanStatus::NotTried: return "not_tried";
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
class SeededRRTstar : public og::RRTstar {
 public:
  SeededRRTstar(const ob::SpaceInformationPtr& si, std::uint_fast32_t seed) : og::RRTstar(si) {
    rng_.setLocalSeed(seed);
  }
};
class SeededPathSimplifier : public og::PathSimplifier {
 public:
  SeededPathSimplifier(const ob::SpaceInformationPtr& si, std::uint_fast32_t seed) : og::PathSimplifier(si) {
    rng_.setLocalSeed(seed);
  }
};

/// Uniform samples of the informed set of the path-length objective: the joint-space states x with
/// |x - start| + |goal - x| below the cost bound (a prolate hyperspheroid), within the joint box.
/// Replaces OMPL's PathLengthDirectInfSampler, whose ProlateHyperspheroid runs Eigen template code
/// that this process resolves to another library's instantiation (liborocos-kdl's, linked for the
/// robot model, is loaded first): with the system packages here that crashed BIT*'s setup. OMPL's
/// rejection sampler instead does not return in time once the set is small (BIT* draws a whole
/// batch without looking at the clock: 16 s for a 1 s limit in the measurement).
class EllipsoidInfSampler : public ob::InformedSampler {
 public:
  EllipsoidInfSampler(const ob::ProblemDefinitionPtr& pdef, unsigned max_calls, Rng rng)
      : ob::InformedSampler(pdef, max_calls), rng_(std::move(rng)) {
    base_ = space_->allocStateSampler();
    const auto n = static_cast<Eigen::Index>(space_->getDimension());
    const auto* rv = space_->as<ob::RealVectorStateSpace>();
    start_ = Eigen::Map<const VectorX>(pdef->getStartState(0)->as<ob::RealVectorStateSpace::StateType>()->values, n);
    goal_ = Eigen::Map<const VectorX>(
        pdef->getGoal()->as<ob::GoalState>()->getState()->as<ob::RealVectorStateSpace::StateType>()->values, n);
    low_ = Eigen::Map<const VectorX>(rv->getBounds().low.data(), n);
    high_ = Eigen::Map<const VectorX>(rv->getBounds().high.data(), n);
    box_measure_ = (high_ - low_).prod();
    d_min_ = (goal_ - start_).norm();
    centre_ = 0.5 * (start_ + goal_);
    // Orthonormal basis whose first axis is start -> goal: the Householder reflection taking e1 there.
    basis_ = Eigen::MatrixXd::Identity(n, n);
    if (d_min_ > 0) {
      VectorX v = (goal_ - start_) / d_min_;
      v[0] -= 1;
      if (v.squaredNorm() > 1e-24) basis_ -= 2 * v * v.transpose() / v.squaredNorm();
    }
    unit_ball_ = std::pow(M_PI, 0.5 * static_cast<double>(n)) / std::tgamma(0.5 * static_cast<double>(n) + 1);
  }

  bool sampleUniform(ob::State* s, const ob::Cost& max_cost) override {
    return sampleUniform(s, ob::Cost(0), max_cost);
  }

  bool sampleUniform(ob::State* s, const ob::Cost& min_cost, const ob::Cost& max_cost) override {
    const double cmax = max_cost.value(), cmin = min_cost.value();
    // Draw from the smaller of ellipsoid and box, reject by the other (as OMPL's direct sampler).
    const bool from_ellipsoid = std::isfinite(cmax) && ellipsoidMeasure(cmax) < box_measure_;
    double* v = s->as<ob::RealVectorStateSpace::StateType>()->values;
    const auto n = start_.size();
    const unsigned tries = cmax > d_min_ ? std::min(numIters_, kMaxTries) : 0;  // else the set is empty
    for (unsigned i = 0; i < tries; ++i) {
      if (from_ellipsoid) {
        VectorX x(n);
        for (Eigen::Index j = 0; j < n; ++j) x[j] = rng_.normal(0, 1);
        x *= std::pow(rng_.uniform(), 1.0 / static_cast<double>(n)) / x.norm();
        const double a = 0.5 * cmax, b = 0.5 * std::sqrt(std::max(0.0, cmax * cmax - d_min_ * d_min_));
        x[0] *= a;
        x.tail(n - 1) *= b;
        const VectorX y = centre_ + basis_ * x;
        if ((y.array() < low_.array()).any() || (y.array() > high_.array()).any()) continue;
        std::copy(y.data(), y.data() + n, v);
      } else {
        base_->sampleUniform(s);
      }
      const double c = heuristic(v);
      if (c < cmax && c >= cmin) return true;
    }
    // BIT* ignores the return value and uses the state: leave a uniform one in the box (it cannot
    // improve the solution, and BIT* prunes it).
    base_->sampleUniform(s);
    return false;
  }

  bool hasInformedMeasure() const override { return true; }
  double getInformedMeasure(const ob::Cost& cost) const override {
    return std::isfinite(cost.value()) ? std::min(box_measure_, ellipsoidMeasure(cost.value())) : box_measure_;
  }

 private:
  /// Bounds the time of a draw, since BIT* does not look at the clock during a batch. Direct
  /// sampling accepts most draws, so 1000 failures in a row practically never happen.
  static constexpr unsigned kMaxTries = 1000;
  double heuristic(const double* v) const {
    const Eigen::Map<const VectorX> x(v, start_.size());
    return (x - start_).norm() + (goal_ - x).norm();
  }
  double ellipsoidMeasure(double c) const {
    if (c <= d_min_) return 0;
    const double b = 0.5 * std::sqrt(c * c - d_min_ * d_min_);
    return unit_ball_ * 0.5 * c * std::pow(b, static_cast<double>(start_.size() - 1));
  }

  Rng rng_;
  ob::StateSamplerPtr base_;
  VectorX start_, goal_, low_, high_, centre_;
  Eigen::MatrixXd basis_;
  double box_measure_ = 0, d_min_ = 0, unit_ball_ = 0;
};

/// Joint-space L2 path length with the informed sampler above, its draws seeded from the plan.
class PathLengthObjective : public ob::PathLengthOptimizationObjective {
 public:
  PathLengthObjective(const ob::SpaceInformationPtr& si, Rng rng)
      : ob::PathLengthOptimizationObjective(si), rng_(std::move(rng)) {}
  ob::InformedSamplerPtr allocInformedStateSampler(const ob::ProblemDefinitionPtr& pdef,
                                                   unsigned int max_calls) const override {
    return std::make_shared<EllipsoidInfSampler>(pdef, max_calls, rng_.fork(count_++));
  }

 private:
  Rng rng_;
  mutable std::uint64_t count_ = 0;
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

/// The first sub-state k (1..n, see segmentSteps) of the segment a -> b that is invalid, 0 when all
/// are valid. The segment's first state is not checked: it is the end of the previous segment.
int firstInvalidStep(const CollisionChecker& checker, const double* a, const double* b, int dof, double step_rad,
                     double max_l2_rad) {
  const int n = segmentSteps(a, b, dof, step_rad, max_l2_rad);
  VectorX q(dof);
  for (int k = 1; k <= n; ++k) {
    segmentState(a, b, dof, k, n, q.data());
    if (!checker.isValid(q)) return k;
  }
  return 0;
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
    const int k = firstInvalidStep(checker_, a, b, dof_, step_, max_l2_);
    if (k > 0) {
      const int n = segmentSteps(a, b, dof_, step_, max_l2_);
      last_valid.second = static_cast<double>(k - 1) / n;
      if (last_valid.first) {
        double* out = last_valid.first->as<ob::RealVectorStateSpace::StateType>()->values;
        segmentState(a, b, dof_, k - 1, n, out);
      }
      ++invalid_;
      return false;
    }
    ++valid_;
    return true;
  }

 private:
  const CollisionChecker& checker_;
  int dof_;
  double step_, max_l2_;
};

/// Random streams of a plan besides the samplers' (which are numbered 0, 1, ... from its seed).
constexpr std::uint64_t kShortcutStream = 1ull << 40;
constexpr std::uint64_t kInformedStream = (1ull << 40) + 1;
/// Seed of the samplers the state space's own set-up allocates (independent of any plan).
constexpr std::uint64_t kSetupStream = (1ull << 40) + 2;
/// Shortcut attempts per round. A round's gain decides convergence, so a round must be long
/// enough that "no gain" means the path is locally short rather than that the draws were unlucky;
/// 100 rounds of no tolerance gain 1 % over the converged path in the measurement.
constexpr int kShortcutAttemptsPerRound = 100;

/// Random shortcutting between points anywhere on the path (not only its vertices), accepting a
/// shortcut only when it shortens the path and every segment it creates passes the dense check.
/// OMPL's PathSimplifier::shortcutPath checks only the new connecting segment: the pieces of the
/// old segments it keeps up to the cut points are re-interpolated at different sub-states, which
/// nobody checked, and in the measurement that made the final check reject 10 of 36 paths. Here
/// those pieces are checked too, so the final check cannot trip.
class Shortcutter {
 public:
  /// valid(a, b): the dense check of segment a -> b (b included, a assumed valid).
  Shortcutter(std::function<bool(const VectorX&, const VectorX&)> valid, Rng rng)
      : valid_(std::move(valid)), rng_(std::move(rng)) {}

  /// Joint-space L2, as the planner's. (A metric weighting each joint by how far it moves the
  /// camera was measured and gave the same camera paths within 1 %; see docs/PLANNING.md.)
  static double distance(const VectorX& a, const VectorX& b) { return (a - b).norm(); }
  double length(const std::vector<VectorX>& path) const {
    double l = 0;
    for (std::size_t i = 1; i < path.size(); ++i) l += distance(path[i - 1], path[i]);
    return l;
  }

  /// One round of `attempts` tries.
  void round(std::vector<VectorX>& path, int attempts) {
    for (int i = 0; i < attempts && path.size() > 2; ++i) tryOnce(path);
  }

 private:
  /// A point of the path at arc length t: on vertex `index` (vertex) or inside segment
  /// index -> index + 1.
  struct Point {
    std::size_t index = 0;
    bool vertex = false;
    VectorX q;
    double t = 0;
  };
  Point pointAt(const std::vector<VectorX>& path, const std::vector<double>& cum, double t, double snap) const {
    Point p;
    const auto it = std::upper_bound(cum.begin(), cum.end(), t);
    std::size_t i = it == cum.begin() ? 0 : static_cast<std::size_t>(it - cum.begin()) - 1;
    i = std::min(i, path.size() - 2);
    if (t - cum[i] <= snap) {
      p = {i, true, path[i], cum[i]};
    } else if (cum[i + 1] - t <= snap) {
      p = {i + 1, true, path[i + 1], cum[i + 1]};
    } else {
      const double f = (t - cum[i]) / (cum[i + 1] - cum[i]);
      p = {i, false, path[i] + f * (path[i + 1] - path[i]), t};
    }
    return p;
  }

  void tryOnce(std::vector<VectorX>& path) {
    std::vector<double> cum(path.size(), 0.0);
    for (std::size_t i = 1; i < path.size(); ++i) cum[i] = cum[i - 1] + distance(path[i - 1], path[i]);
    const double total = cum.back();
    if (!(total > 0)) return;
    const double snap = kSnapFraction * total;
    double t0 = rng_.uniform(0, total), t1 = rng_.uniform(0, total);
    if (t0 > t1) std::swap(t0, t1);
    const Point p0 = pointAt(path, cum, t0, snap), p1 = pointAt(path, cum, t1, snap);
    // Original vertices strictly between the two points; none: both lie on one segment.
    const std::size_t first_inside = p0.index + 1;
    const std::size_t last_inside = p1.vertex ? p1.index - std::min<std::size_t>(p1.index, 1) : p1.index;
    if (p1.vertex && p1.index == 0) return;
    if (first_inside > last_inside) return;
    const double gain = (p1.t - p0.t) - distance(p0.q, p1.q);
    if (!(gain > kMinGainFraction * total)) return;
    // The connecting segment first (it is the one most likely to fail), then the kept pieces.
    if (!valid_(p0.q, p1.q)) return;
    if (!p0.vertex && !valid_(path[p0.index], p0.q)) return;
    if (!p1.vertex && !valid_(p1.q, path[p1.index + 1])) return;
    std::vector<VectorX> out;
    out.reserve(path.size());
    out.insert(out.end(), path.begin(), path.begin() + static_cast<std::ptrdiff_t>(p0.index) + 1);
    if (!p0.vertex) out.push_back(p0.q);
    if (!p1.vertex) out.push_back(p1.q);
    const std::size_t resume = p1.vertex ? p1.index : p1.index + 1;
    out.insert(out.end(), path.begin() + static_cast<std::ptrdiff_t>(resume), path.end());
    path.swap(out);
  }

  /// Points closer than this fraction of the path length to a vertex snap to it (as OMPL's
  /// snapToVertex), which lets vertices disappear instead of piling up.
  static constexpr double kSnapFraction = 0.005;
  /// Shortcuts that gain less than this fraction of the length are not worth a vertex.
  static constexpr double kMinGainFraction = 1e-6;
  std::function<bool(const VectorX&, const VectorX&)> valid_;
  Rng rng_;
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

/// A planner's allocator beside its registry entry (OMPL's PlannerAllocator, with the plan's seed).
struct PlannerDef {
  PlannerEntry entry;
  std::function<ob::PlannerPtr(const ob::SpaceInformationPtr&, std::uint_fast32_t seed, double range_rad)> alloc;
};

const std::vector<PlannerDef>& plannerDefs() {
  static const std::vector<PlannerDef> defs = {
      {{"rrt_connect", "OMPL RRT-Connect, stopped at its first path (reproducible)", false},
       [](const ob::SpaceInformationPtr& si, std::uint_fast32_t seed, double range) -> ob::PlannerPtr {
         auto p = std::make_shared<SeededRRTConnect>(si, seed);
         if (range > 0) p->setRange(range);
         return p;
       }},
      {{"rrt_star", "OMPL RRT*, asymptotically optimal in joint-space path length", true},
       [](const ob::SpaceInformationPtr& si, std::uint_fast32_t seed, double range) -> ob::PlannerPtr {
         auto p = std::make_shared<SeededRRTstar>(si, seed);
         if (range > 0) p->setRange(range);
         return p;
       }},
      {{"bit_star", "OMPL BIT*, asymptotically optimal in joint-space path length", true},
       [](const ob::SpaceInformationPtr& si, std::uint_fast32_t, double) -> ob::PlannerPtr {
         return std::make_shared<og::BITstar>(si);
       }},
  };
  return defs;
}

const PlannerDef& plannerDef(const std::string& name) {
  for (const PlannerDef& d : plannerDefs())
    if (d.entry.name == name) return d;
  throw std::logic_error("MotionPlanner: planner \"" + name + "\" passed validate()");
}

/// The plan's 32-bit seed of OMPL's own RNGs (the planners' and the simplifier's).
std::uint_fast32_t seed32Of(std::uint64_t seed) {
  return static_cast<std::uint_fast32_t>(Rng::splitmix64(seed) & 0xffffffffu);
}

}  // namespace

const Registry<PlannerEntry>& planners() {
  static const Registry<PlannerEntry> registry = [] {
    std::vector<PlannerEntry> entries;
    for (const PlannerDef& d : plannerDefs()) entries.push_back(d.entry);
    return Registry<PlannerEntry>("planning.planner", "planner", std::move(entries));
  }();
  return registry;
}

std::vector<VectorX> densifyPath(const std::vector<VectorX>& waypoints, double step_rad, double max_l2_rad) {
  std::vector<VectorX> out;
  if (waypoints.empty()) return out;
  const int dof = static_cast<int>(waypoints.front().size());
  out.push_back(waypoints.front());
  for (std::size_t i = 0; i + 1 < waypoints.size(); ++i) {
    const double* a = waypoints[i].data();
    const double* b = waypoints[i + 1].data();
    const int n = segmentSteps(a, b, dof, step_rad, max_l2_rad);
    for (int k = 1; k <= n; ++k) {
      VectorX q(dof);
      segmentState(a, b, dof, k, n, q.data());
      out.push_back(std::move(q));
    }
  }
  return out;
}

std::optional<std::string> firstInvalidState(const CollisionChecker& checker, const std::vector<VectorX>& states) {
  for (std::size_t i = 0; i < states.size(); ++i)
    if (auto c = checker.firstCollision(states[i]))
      return "interpolated state " + std::to_string(i) + "/" + std::to_string(states.size()) + " " +
             formatQ(states[i]) + ": " + c->describe();
  return std::nullopt;
}

ShortcutResult shortcutPath(std::vector<VectorX> waypoints, const SegmentCheck& segment_valid,
                            const PlannerConfig& config, std::uint64_t seed) {
  ShortcutResult r;
  Shortcutter shortcutter(segment_valid, Rng(seed).fork(kShortcutStream));
  // Converged = a round gains less than the tolerance: decided by lengths and the round count
  // only, so the result does not depend on the machine. The clock is a safety net.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(config.shortcut_time_limit_s);
  double length = shortcutter.length(waypoints);
  while (r.rounds < config.shortcut_rounds_max && waypoints.size() > 2) {
    shortcutter.round(waypoints, kShortcutAttemptsPerRound);
    ++r.rounds;
    const double shorter = shortcutter.length(waypoints);
    const bool converged = length - shorter < config.shortcut_tolerance * length;
    length = shorter;
    if (converged) break;
    if (config.shortcut_time_limit_s > 0 && std::chrono::steady_clock::now() > deadline) {
      r.cut_off = true;
      spdlog::warn("planning: shortcutting stopped by shortcut_time_limit_s = {} s after {} rounds (path not "
                   "reproducible)", config.shortcut_time_limit_s, r.rounds);
      break;
    }
  }
  r.waypoints = std::move(waypoints);
  return r;
}

/// The OMPL objects of one snapshot: built once, shared by every solve on it.
struct PlanningSession::Impl {
  const robot::RobotModel* robot;
  const PlannerConfig* config;
  const CollisionChecker* checker;
  int dof = 0;
  double max_l2 = 0;
  std::shared_ptr<ob::RealVectorStateSpace> space;
  ob::SpaceInformationPtr si;
  std::shared_ptr<DenseMotionValidator> validator;
  std::uint64_t setup_samplers = 0;  ///< samplers the set-up allocated (see the constructor)

  /// OMPL states from our vectors and back.
  void fill(ob::ScopedState<ob::RealVectorStateSpace>& s, const VectorX& q) const {
    for (int i = 0; i < dof; ++i) s[static_cast<unsigned>(i)] = q[i];
  }
  std::vector<VectorX> toVectors(const og::PathGeometric& path) const {
    std::vector<VectorX> out;
    for (std::size_t i = 0; i < path.getStateCount(); ++i) out.push_back(toVector(path.getState(i), dof));
    return out;
  }
  og::PathGeometric toPath(const std::vector<VectorX>& w) const {
    og::PathGeometric path(si);
    ob::ScopedState<ob::RealVectorStateSpace> s(space);
    for (const VectorX& q : w) {
      fill(s, q);
      path.append(s.get());
    }
    return path;
  }
};

PlanningSession::PlanningSession(const MotionPlanner& planner, const CollisionChecker& checker)
    : impl_(std::make_unique<Impl>()) {
  initOmplOnce();
  Impl& m = *impl_;
  m.robot = &planner.robot();
  m.config = &planner.config();
  m.checker = &checker;
  m.dof = m.robot->dof();
  const int dof = m.dof;
  m.space = std::make_shared<ob::RealVectorStateSpace>(static_cast<unsigned>(dof));
  ob::RealVectorBounds bounds(static_cast<unsigned>(dof));
  double extent2 = 0;
  for (int i = 0; i < dof; ++i) {
    bounds.setLow(static_cast<unsigned>(i), m.robot->lowerLimits()[i]);
    bounds.setHigh(static_cast<unsigned>(i), m.robot->upperLimits()[i]);
    extent2 += std::pow(m.robot->upperLimits()[i] - m.robot->lowerLimits()[i], 2);
  }
  m.space->setBounds(bounds);
  m.space->setLongestValidSegmentFraction(m.config->validity_resolution);
  m.max_l2 = m.config->validity_resolution * std::sqrt(extent2);
  m.si = std::make_shared<ob::SpaceInformation>(m.space);
  m.si->setStateValidityChecker([&checker, dof](const ob::State* s) { return checker.isValid(toVector(s, dof)); });
  m.validator = std::make_shared<DenseMotionValidator>(m.si.get(), checker, dof, m.config->interpolation_step_rad, m.max_l2);
  m.si->setMotionValidator(m.validator);
  // The state space's set-up allocates samplers of its own (its default projection estimates cell
  // sizes from samples). Count them: each solve numbers its samplers after them, as when the
  // set-up ran inside every plan, so a plan's samplers are the same whether or not the session is
  // shared. Their draws only size projections, which none of our planners uses.
  auto setup_samplers = std::make_shared<std::atomic<std::uint64_t>>(0);
  m.space->setStateSamplerAllocator([setup_samplers](const ob::StateSpace* s) -> ob::StateSamplerPtr {
    return std::make_shared<SeededSampler>(s, Rng(kSetupStream).fork((*setup_samplers)++).seed());
  });
  m.si->setup();
  m.setup_samplers = *setup_samplers;
}

PlanningSession::~PlanningSession() = default;

double PlanningSession::maxL2Step() const { return impl_->max_l2; }

bool PlanningSession::segmentValid(const VectorX& a, const VectorX& b) const {
  const Impl& m = *impl_;
  return firstInvalidStep(*m.checker, a.data(), b.data(), m.dof, m.config->interpolation_step_rad, m.max_l2) == 0;
}

SolveResult PlanningSession::solve(const VectorX& start, const VectorX& goal, std::uint64_t seed) {
  Impl& m = *impl_;
  const PlannerConfig& cfg = *m.config;
  // Every random draw of this solve derives from `seed`: samplers are numbered in the
  // (deterministic) order OMPL allocates them, after the set-up's.
  const Rng base_rng(seed);
  auto sampler_count = std::make_shared<std::atomic<std::uint64_t>>(m.setup_samplers);
  m.space->setStateSamplerAllocator([base_rng, sampler_count](const ob::StateSpace* s) -> ob::StateSamplerPtr {
    return std::make_shared<SeededSampler>(s, base_rng.fork((*sampler_count)++).seed());
  });
  auto pdef = std::make_shared<ob::ProblemDefinition>(m.si);
  ob::ScopedState<ob::RealVectorStateSpace> s_start(m.space), s_goal(m.space);
  m.fill(s_start, start);
  m.fill(s_goal, goal);
  pdef->setStartAndGoalStates(s_start, s_goal);

  SolveResult r;
  if (cfg.try_direct && m.validator->checkMotion(s_start.get(), s_goal.get())) {
    r.status = PlanStatus::Success;
    r.direct = true;
    r.waypoints = {start, goal};
    return r;
  }
  const PlannerDef& def = plannerDef(cfg.planner);
  ob::PlannerPtr planner = def.alloc(m.si, seed32Of(seed), cfg.range_rad);
  if (def.entry.optimizing)
    pdef->setOptimizationObjective(std::make_shared<PathLengthObjective>(m.si, base_rng.fork(kInformedStream)));
  planner->setProblemDefinition(pdef);
  planner->setup();
  const ob::PlannerStatus status = planner->solve(ob::timedPlannerTerminationCondition(cfg.time_limit_s));
  const auto fail = [&](PlanStatus st, std::string message) {
    r.status = st;
    r.message = std::move(message);
    return r;
  };
  switch (ob::PlannerStatus::StatusType(status)) {
    case ob::PlannerStatus::EXACT_SOLUTION:
      break;
    case ob::PlannerStatus::APPROXIMATE_SOLUTION:
      return fail(PlanStatus::Approximate,
                  "only an approximate solution within " + std::to_string(cfg.time_limit_s) + " s (discarded)");
    case ob::PlannerStatus::TIMEOUT:
      return fail(PlanStatus::Timeout, "no solution within " + std::to_string(cfg.time_limit_s) + " s");
    case ob::PlannerStatus::INVALID_START:
      return fail(PlanStatus::InvalidStart, "OMPL rejected the start state");
    case ob::PlannerStatus::INVALID_GOAL:
      return fail(PlanStatus::InvalidGoal, "OMPL rejected the goal state");
    default:
      return fail(PlanStatus::Failed, std::string("OMPL: ") + status.asString());
  }
  if (!pdef->hasExactSolution()) return fail(PlanStatus::Failed, "OMPL reported a solution but holds none");
  r.status = PlanStatus::Success;
  r.waypoints = m.toVectors(*pdef->getSolutionPath()->as<og::PathGeometric>());
  return r;
}

ShortcutResult PlanningSession::shorten(std::vector<VectorX> waypoints, std::uint64_t seed) const {
  const Impl& m = *impl_;
  if (!m.config->simplify || waypoints.size() <= 2) return {std::move(waypoints), 0, false};
  if (m.config->shortcut_rounds_max > 0)
    return shortcutPath(std::move(waypoints), [this](const VectorX& a, const VectorX& b) { return segmentValid(a, b); },
                        *m.config, seed);
  og::PathGeometric path = m.toPath(waypoints);
  SeededPathSimplifier simplifier(m.si, seed32Of(seed) ^ 0x5bd1e995u);
  simplifier.simplifyMax(path);
  return {m.toVectors(path), 0, false};
}

PlanResult PlanningSession::plan(const VectorX& start, const VectorX& goal, std::uint64_t seed) {
  const auto t0 = std::chrono::steady_clock::now();
  const Impl& m = *impl_;
  const PlannerConfig& cfg = *m.config;
  if (start.size() != m.dof || goal.size() != m.dof)
    throw std::invalid_argument("MotionPlanner::plan: start/goal sizes " + std::to_string(start.size()) + "/" +
                                std::to_string(goal.size()) + " differ from the robot's " + std::to_string(m.dof) +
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
  const CollisionChecker& checker = *m.checker;
  if (auto c = checker.firstCollision(start)) return finish(PlanStatus::InvalidStart, "start " + formatQ(start) + ": " + c->describe());
  if (auto c = checker.firstCollision(goal)) return finish(PlanStatus::InvalidGoal, "goal " + formatQ(goal) + ": " + c->describe());
  if (cfg.camera_line.enabled) {
    if (auto line = cameraLinePath(*m.robot, checker, start, goal, cfg.interpolation_step_rad, cfg.camera_line)) {
      r.camera_line = true;
      r.waypoints = {line->front(), line->back()};
      r.interpolated = std::move(*line);
      return finish(PlanStatus::Success, "camera line, " + std::to_string(r.interpolated.size()) + " interpolated states");
    }
  }
  SolveResult solved = solve(start, goal, seed);
  if (solved.status != PlanStatus::Success) return finish(solved.status, std::move(solved.message));
  r.direct = solved.direct;
  ShortcutResult shortened = shorten(std::move(solved.waypoints), seed);
  r.shortcut_rounds = shortened.rounds;
  r.waypoints = std::move(shortened.waypoints);
  // The shortening keeps the endpoints, but pin them exactly to the request.
  r.waypoints.front() = start;
  r.waypoints.back() = goal;
  r.interpolated = densifyPath(r.waypoints, cfg.interpolation_step_rad, m.max_l2);
  // Defensive: by construction every state passed a motion check already.
  if (auto bad = firstInvalidState(checker, r.interpolated)) return finish(PlanStatus::Failed, std::move(*bad));
  std::ostringstream msg;
  msg << r.waypoints.size() << " waypoints, " << r.interpolated.size() << " interpolated states";
  if (r.direct) msg << ", direct";
  else msg << ", " << cfg.planner << ", " << r.shortcut_rounds << " shortcut rounds";
  if (shortened.cut_off) msg << " (cut off by shortcut_time_limit_s)";
  return finish(PlanStatus::Success, msg.str());
}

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
  PlanResult r = PlanningSession(*this, checker).plan(start, goal, seed);
  r.planning_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace nbv::planning

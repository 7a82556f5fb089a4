// Time per call of the robot kinematics that view sampling (IK for ~150 candidates per
// iteration) and planning (FK + self-collision per state) lean on. Every IK benchmark runs on the
// same arm with the analytic solver (/ur) and with KDL (/kdl), on the same targets and seeds;
// BM_Fr3Ik times the 7-DOF FR3's (KDL) IK.
//   build-ik/benchmarks/bench_robot
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include "nbv/collision_reference/fcl_reference.hpp"
#include "nbv/robot/robot_model.hpp"
#include "nbv/robot_meshes/robot_meshes.hpp"

using namespace nbv;
using namespace nbv::robot;

namespace {

const RobotModel& ur10e() {
  static const RobotModel robot(loadRobotConfig(std::string(NBV_SOURCE_DIR) + "/robots/ur10e.yaml"),
                                Isometry3::Identity());
  return robot;
}

/// The shipped arm on the given IK solver (robots/ur10e.yaml selects ur; kdl is the reference).
const RobotModel& ur10e(IkSolver solver) {
  static const RobotModel kdl = [] {
    RobotConfig cfg = loadRobotConfig(std::string(NBV_SOURCE_DIR) + "/robots/ur10e.yaml");
    cfg.kinematics = KinematicsConfig{};
    return RobotModel(cfg, Isometry3::Identity());
  }();
  return solver == IkSolver::Ur ? ur10e() : kdl;
}

std::vector<VectorX> configurations(int n, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<VectorX> out;
  for (int i = 0; i < n; ++i) out.push_back(ur10e().randomConfiguration(rng));
  return out;
}

void BM_ForwardKinematics(benchmark::State& state) {
  const auto qs = configurations(256, 1);
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(ur10e().cameraPose(qs[i++ % qs.size()]));
}
BENCHMARK(BM_ForwardKinematics);

void BM_LinkPoses(benchmark::State& state) {
  const auto qs = configurations(256, 2);
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(ur10e().linkPoses(qs[i++ % qs.size()]));
}
BENCHMARK(BM_LinkPoses);

/// FCL's self-collision verdict (nbv::collision_reference; the planner's own test is in
/// bench_planning's BM_IsValid).
void BM_SelfCollides(benchmark::State& state) {
  const auto qs = configurations(256, 3);
  const collision_reference::FclSelfCollision fcl(ur10e());
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(fcl.collides(qs[i++ % qs.size()]));
}
BENCHMARK(BM_SelfCollides);

/// Reachable camera poses (FK of random configurations), IK seeded from a different random
/// configuration, as view sampling does. Reports the success rate; time is the mean per call.
void BM_IkReachable(benchmark::State& state, IkSolver solver) {
  const RobotModel& robot = ur10e(solver);
  const auto qs = configurations(512, 4);
  const auto seeds = configurations(512, 5);
  std::vector<Isometry3> targets;
  for (const auto& q : qs) targets.push_back(robot.cameraPose(q));
  Rng rng(6);
  std::size_t i = 0, ok = 0;
  for (auto _ : state) {
    const auto sol = robot.inverseKinematics(targets[i % targets.size()], seeds[i % seeds.size()], rng);
    ok += sol.has_value();
    ++i;
  }
  state.counters["success"] = static_cast<double>(ok) / static_cast<double>(i);
}
BENCHMARK_CAPTURE(BM_IkReachable, ur, IkSolver::Ur)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_IkReachable, kdl, IkSolver::Kdl)->Unit(benchmark::kMicrosecond);

/// Consecutive views: the seed is the target configuration plus up to 0.05 rad per joint, the
/// case where KDL converges fastest. `same_branch` = fraction of answers on the target's branch.
void BM_IkNearSeed(benchmark::State& state, IkSolver solver) {
  const RobotModel& robot = ur10e(solver);
  const auto qs = configurations(512, 12);
  std::vector<Isometry3> targets;
  std::vector<VectorX> seeds;
  Rng noise(13);
  for (const auto& q : qs) {
    targets.push_back(robot.cameraPose(q));
    VectorX seed = q;
    for (int j = 0; j < seed.size(); ++j) seed(j) += noise.uniform(-0.05, 0.05);
    seeds.push_back(seed);
  }
  Rng rng(14);
  std::size_t i = 0, same = 0;
  for (auto _ : state) {
    const std::size_t k = i % targets.size();
    const auto sol = robot.inverseKinematics(targets[k], seeds[k], rng);
    same += sol && (*sol - qs[k]).norm() < 1e-4;
    ++i;
  }
  state.counters["same_branch"] = static_cast<double>(same) / static_cast<double>(i);
}
BENCHMARK_CAPTURE(BM_IkNearSeed, ur, IkSolver::Ur)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_IkNearSeed, kdl, IkSolver::Kdl)->Unit(benchmark::kMicrosecond);

/// Every solution (inverseKinematicsAll): the 8 analytic branches vs the seed and all 30 KDL
/// restarts. `solutions` = mean number returned.
void BM_IkAll(benchmark::State& state, IkSolver solver) {
  const RobotModel& robot = ur10e(solver);
  const auto qs = configurations(128, 15);
  const auto seeds = configurations(128, 16);
  std::vector<Isometry3> targets;
  for (const auto& q : qs) targets.push_back(robot.cameraPose(q));
  Rng rng(17);
  std::size_t i = 0, n = 0;
  for (auto _ : state) {
    n += robot.inverseKinematicsAll(targets[i % targets.size()], seeds[i % seeds.size()], rng).size();
    ++i;
  }
  state.counters["solutions"] = static_cast<double>(n) / static_cast<double>(i);
}
BENCHMARK_CAPTURE(BM_IkAll, ur, IkSolver::Ur)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_IkAll, kdl, IkSolver::Kdl)->Unit(benchmark::kMicrosecond);

/// Median IK time over 500 reachable targets from random seeds (the < 1 ms goal is on the median).
void BM_IkReachableMedian(benchmark::State& state, IkSolver solver) {
  const RobotModel& robot = ur10e(solver);
  const auto qs = configurations(500, 7);
  const auto seeds = configurations(500, 8);
  for (auto _ : state) {
    std::vector<double> us;
    Rng rng(9);
    for (std::size_t i = 0; i < qs.size(); ++i) {
      const Isometry3 target = robot.cameraPose(qs[i]);
      const auto t0 = std::chrono::steady_clock::now();
      benchmark::DoNotOptimize(robot.inverseKinematics(target, seeds[i], rng));
      us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    }
    std::sort(us.begin(), us.end());
    state.counters["median_us"] = us[us.size() / 2];
    state.counters["p90_us"] = us[us.size() * 9 / 10];
    state.counters["max_us"] = us.back();
  }
}
BENCHMARK_CAPTURE(BM_IkReachableMedian, ur, IkSolver::Ur)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_IkReachableMedian, kdl, IkSolver::Kdl)->Unit(benchmark::kMillisecond)->Iterations(1);

/// Targets 3 m away: rejected by the reach bound before any solver runs.
void BM_IkUnreachableFar(benchmark::State& state, IkSolver solver) {
  const RobotModel& robot = ur10e(solver);
  Isometry3 far = Isometry3::Identity();
  far.translation() = Vec3(3.0, 0.0, 0.5);
  Rng rng(10);
  const VectorX seed = VectorX::Zero(6);
  for (auto _ : state) benchmark::DoNotOptimize(robot.inverseKinematics(far, seed, rng));
}
BENCHMARK_CAPTURE(BM_IkUnreachableFar, ur, IkSolver::Ur);
BENCHMARK_CAPTURE(BM_IkUnreachableFar, kdl, IkSolver::Kdl);

/// Targets inside the reach bound but out of the arm's true reach (1.4 m from the shoulder):
/// without the numerical reach bound every KDL restart would run to failure here (~6.5 ms).
void BM_IkUnreachableNearBound(benchmark::State& state, IkSolver solver) {
  const RobotModel& robot = ur10e(solver);
  Isometry3 edge = Isometry3::Identity();
  edge.translation() = Vec3(1.4, 0.0, 0.3);
  Rng rng(11);
  const VectorX seed = VectorX::Zero(6);
  for (auto _ : state) benchmark::DoNotOptimize(robot.inverseKinematics(edge, seed, rng));
}
BENCHMARK_CAPTURE(BM_IkUnreachableNearBound, ur, IkSolver::Ur);
BENCHMARK_CAPTURE(BM_IkUnreachableNearBound, kdl, IkSolver::Kdl);

/// Close to the base, looking outwards: the wrist-2 centre would be 0.14 m from the base axis,
/// inside the d4 = 0.174 m cylinder no UR wrist can enter. No reach bound catches it; KDL runs
/// every restart to failure, the analytic solver sees it in the shoulder-pan equation.
void BM_IkUnreachableInside(benchmark::State& state, IkSolver solver) {
  const RobotModel& robot = ur10e(solver);
  Isometry3 inner = Isometry3::Identity();
  inner.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // optical axis +x, image x = -y
  inner.translation() = Vec3(0.05, 0.0, 0.9);
  Rng rng(18);
  const VectorX seed = VectorX::Zero(6);
  for (auto _ : state) benchmark::DoNotOptimize(robot.inverseKinematics(inner, seed, rng));
}
BENCHMARK_CAPTURE(BM_IkUnreachableInside, ur, IkSolver::Ur);
BENCHMARK_CAPTURE(BM_IkUnreachableInside, kdl, IkSolver::Kdl)->Unit(benchmark::kMillisecond);

/// The 7-DOF FR3 (robots/fr3.yaml, ik: kdl): reachable targets from random configurations, seeded
/// from another random configuration (arg 0, as view sampling) or from the target's configuration
/// plus up to 0.05 rad per joint (arg 1, consecutive views). `success` = a solution was returned,
/// `near` = within 0.05 rad (L2) of the target's configuration: the redundant arm kept its posture.
void BM_Fr3Ik(benchmark::State& state) {
  robot_meshes::install();
  static const RobotModel robot(loadRobotConfig(std::string(NBV_SOURCE_DIR) + "/robots/fr3.yaml"),
                                Isometry3::Identity());
  Rng cfg(21), noise(22);
  std::vector<VectorX> qs, seeds;
  std::vector<Isometry3> targets;
  for (int i = 0; i < 512; ++i) {
    qs.push_back(robot.randomConfiguration(cfg));
    targets.push_back(robot.cameraPose(qs.back()));
    VectorX seed = robot.randomConfiguration(cfg);
    if (state.range(0) == 1) {
      seed = qs.back();
      for (int j = 0; j < seed.size(); ++j) seed(j) += noise.uniform(-0.05, 0.05);
    }
    seeds.push_back(seed);
  }
  Rng rng(23);
  std::size_t i = 0, ok = 0, near = 0;
  for (auto _ : state) {
    const std::size_t k = i % targets.size();
    const auto sol = robot.inverseKinematics(targets[k], seeds[k], rng);
    ok += sol.has_value();
    near += sol && (*sol - qs[k]).norm() < 0.05;
    ++i;
  }
  state.counters["success"] = static_cast<double>(ok) / static_cast<double>(i);
  state.counters["near"] = static_cast<double>(near) / static_cast<double>(i);
}
BENCHMARK(BM_Fr3Ik)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();

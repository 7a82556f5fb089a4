// Time per call of the robot kinematics that view sampling (IK for ~150 candidates per
// iteration) and planning (FK + self-collision per state) lean on.
//   build-robot/benchmarks/bench_robot
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include "nbv/robot/robot_model.hpp"

using namespace nbv;
using namespace nbv::robot;

namespace {

const RobotModel& ur10e() {
  static const RobotModel robot(loadRobotConfig(std::string(NBV_SOURCE_DIR) + "/robots/ur10e.yaml"),
                                Isometry3::Identity());
  return robot;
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

void BM_SelfCollides(benchmark::State& state) {
  const auto qs = configurations(256, 3);
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(ur10e().selfCollides(qs[i++ % qs.size()]));
}
BENCHMARK(BM_SelfCollides);

/// Reachable camera poses (FK of random configurations), IK seeded from a different random
/// configuration, as view sampling does. Reports the success rate; time is the mean per call.
void BM_IkReachable(benchmark::State& state) {
  const auto qs = configurations(512, 4);
  const auto seeds = configurations(512, 5);
  std::vector<Isometry3> targets;
  for (const auto& q : qs) targets.push_back(ur10e().cameraPose(q));
  Rng rng(6);
  std::size_t i = 0, ok = 0;
  for (auto _ : state) {
    const auto sol = ur10e().inverseKinematics(targets[i % targets.size()], seeds[i % seeds.size()], rng);
    ok += sol.has_value();
    ++i;
  }
  state.counters["success"] = static_cast<double>(ok) / static_cast<double>(i);
}
BENCHMARK(BM_IkReachable)->Unit(benchmark::kMicrosecond);

/// Median IK time over 500 reachable targets (the < 1 ms goal is on the median).
void BM_IkReachableMedian(benchmark::State& state) {
  const auto qs = configurations(500, 7);
  const auto seeds = configurations(500, 8);
  for (auto _ : state) {
    std::vector<double> us;
    Rng rng(9);
    for (std::size_t i = 0; i < qs.size(); ++i) {
      const Isometry3 target = ur10e().cameraPose(qs[i]);
      const auto t0 = std::chrono::steady_clock::now();
      benchmark::DoNotOptimize(ur10e().inverseKinematics(target, seeds[i], rng));
      us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    }
    std::sort(us.begin(), us.end());
    state.counters["median_us"] = us[us.size() / 2];
    state.counters["p90_us"] = us[us.size() * 9 / 10];
    state.counters["max_us"] = us.back();
  }
}
BENCHMARK(BM_IkReachableMedian)->Unit(benchmark::kMillisecond)->Iterations(1);

/// Targets 3 m away: rejected by the reach bound before any solver runs.
void BM_IkUnreachableFar(benchmark::State& state) {
  Isometry3 far = Isometry3::Identity();
  far.translation() = Vec3(3.0, 0.0, 0.5);
  Rng rng(10);
  const VectorX seed = VectorX::Zero(6);
  for (auto _ : state) benchmark::DoNotOptimize(ur10e().inverseKinematics(far, seed, rng));
}
BENCHMARK(BM_IkUnreachableFar);

/// Targets inside the reach bound but out of the arm's true reach (1.4 m from the shoulder):
/// the worst case, every restart runs to failure.
void BM_IkUnreachableNearBound(benchmark::State& state) {
  Isometry3 edge = Isometry3::Identity();
  edge.translation() = Vec3(1.4, 0.0, 0.3);
  Rng rng(11);
  const VectorX seed = VectorX::Zero(6);
  for (auto _ : state) benchmark::DoNotOptimize(ur10e().inverseKinematics(edge, seed, rng));
}
BENCHMARK(BM_IkUnreachableNearBound)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

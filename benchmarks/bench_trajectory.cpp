// Timing a planner-like joint path (UR10e limits; 2..8 straight segments interpolated every
// 0.01 rad, as the planner's path is) with nbv::trajectory::parameterise against the timing the
// ROS node used before issue 25: each waypoint-to-waypoint segment as long as its slowest joint
// needs at the velocity limit, no acceleration limit, velocities jumping at every waypoint.
// Reports the compute time per path and, as counters, the motion's duration (s) and the points
// sent. The old timing's duration is the lower bound any acceleration-limited timing has to pay
// more than.
//   build/benchmarks/bench_trajectory
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "nbv/trajectory/time_parameterisation.hpp"

using namespace nbv;

namespace {

trajectory::JointLimits ur10eLimits(double velocity_scale, double acceleration_scale) {
  trajectory::JointLimits l{VectorX(6), VectorX(6)};
  l.max_velocity << 2.0944, 2.0944, 3.1416, 3.1416, 3.1416, 3.1416;  // robots/ur10e.urdf
  l.max_velocity *= velocity_scale;
  l.max_acceleration = VectorX::Constant(6, 5.0 * acceleration_scale);  // robots/ur10e.yaml
  return l;
}

std::vector<VectorX> plannerPath(int segments, std::uint32_t seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  std::vector<VectorX> vertices;
  for (int i = 0; i <= segments; ++i) {
    VectorX q(6);
    for (int j = 0; j < 6; ++j) q(j) = u(gen);
    vertices.push_back(q);
  }
  std::vector<VectorX> path{vertices.front()};
  for (std::size_t i = 1; i < vertices.size(); ++i) {
    const VectorX d = vertices[i] - vertices[i - 1];
    const int n = std::max(1, static_cast<int>(std::ceil(d.cwiseAbs().maxCoeff() / 0.01)));
    for (int k = 1; k <= n; ++k) path.push_back(vertices[i - 1] + d * (double(k) / n));
  }
  return path;
}

/// The timing before issue 25 (ros/nbv_explorer's timeParameterise): per-segment times only.
std::vector<double> velocityOnlyTimes(const std::vector<VectorX>& path, const VectorX& v_max) {
  std::vector<double> times;
  double t = 0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    double segment = 0.01;
    for (Eigen::Index j = 0; j < v_max.size(); ++j)
      segment = std::max(segment, std::abs(path[i](j) - path[i - 1](j)) / v_max(j));
    t += segment;
    times.push_back(t);
  }
  return times;
}

void BM_VelocityOnlyTiming(benchmark::State& state) {
  const auto path = plannerPath(static_cast<int>(state.range(0)), 25);
  const trajectory::JointLimits l = ur10eLimits(0.5, 0.5);
  std::vector<double> times;
  for (auto _ : state) benchmark::DoNotOptimize(times = velocityOnlyTimes(path, l.max_velocity));
  state.counters["duration_s"] = times.back();
  state.counters["points"] = static_cast<double>(times.size());
  state.counters["waypoints"] = static_cast<double>(path.size());
}
BENCHMARK(BM_VelocityOnlyTiming)->Arg(2)->Arg(4)->Arg(8)->Unit(benchmark::kMicrosecond);

void BM_Parameterise(benchmark::State& state) {
  const auto path = plannerPath(static_cast<int>(state.range(0)), 25);
  const trajectory::JointLimits l = ur10eLimits(0.5, 0.5);
  trajectory::Trajectory traj;
  for (auto _ : state) benchmark::DoNotOptimize(traj = trajectory::parameterise(path, l));
  state.counters["duration_s"] = traj.duration();
  state.counters["points"] = static_cast<double>(traj.points.size());
  state.counters["waypoints"] = static_cast<double>(path.size());
}
BENCHMARK(BM_Parameterise)->Arg(2)->Arg(4)->Arg(8)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();

// Google Benchmark cases for view evaluation on shelf_cabinet at 40 mm, a map seen from the start
// pose and one more view, 32 fixed poses looking at the volume's centre from the front.
#include <benchmark/benchmark.h>

#include "nbv/core/look_at.hpp"
#include "nbv/evaluation/view_evaluator.hpp"
#include "nbv/robot/robot_model.hpp"
#include "nbv/scene/ray_caster.hpp"
#include "nbv/scene/scene.hpp"
#include "nbv/sensor_sim/depth_renderer.hpp"

using namespace nbv;

namespace {

struct World {
  scene::Scene sc = scene::loadScene("shelf_cabinet");
  sensor::CameraIntrinsics cam = sensor::CameraIntrinsics::defaults();
  std::unique_ptr<map::OccupancyMap> fast, oct;
  std::vector<Isometry3> poses;

  World() {
    const scene::RayCaster caster(sc);
    sensor_sim::DepthNoise noise;
    noise.enabled = false;
    const sensor_sim::DepthRenderer renderer(caster, cam, noise, 0);
    const robot::RobotModel robot(robot::loadRobotConfig(sc.robot.robot_file), sc.robot.T_W_B);
    VectorX q0(static_cast<Eigen::Index>(sc.robot.start_joints.size()));
    for (std::size_t i = 0; i < sc.robot.start_joints.size(); ++i)
      q0[static_cast<Eigen::Index>(i)] = sc.robot.start_joints[i];
    map::MapConfig mc;
    mc.resolution_m = 0.04;
    fast = map::makeOccupancyMap(mc, sc.exploration_volume);
    mc.backend = "octomap";
    oct = map::makeOccupancyMap(mc, sc.exploration_volume);
    const Vec3 c = sc.exploration_volume.center();
    for (const Isometry3& T : {robot.cameraPose(q0), lookAt(Vec3(0.3, -0.6, 1.3), c)}) {
      Rng rng(1);
      const PointCloud pc = renderer.render(T, rng).cloud;
      fast->integrate(pc);
      oct->integrate(pc);
    }
    Rng rng(7);
    for (int i = 0; i < 32; ++i) {
      const Vec3 eye(rng.uniform(0.2, 0.5), rng.uniform(-0.8, 0.8), rng.uniform(0.4, 1.6));
      poses.push_back(lookAt(eye, c + Vec3(rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3))));
    }
  }
};

World& world() {
  static World w;
  return w;
}

void BM_VoxelSorting(benchmark::State& state) {
  World& w = world();
  const evaluation::EvaluationContext ctx(*w.fast);
  const evaluation::VoxelSortingEvaluator ev(w.cam);
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(ev.evaluate(ctx, w.poses[i++ % w.poses.size()]).n_first);
}
BENCHMARK(BM_VoxelSorting)->Unit(benchmark::kMillisecond);

void BM_VoxelSortingOctomap(benchmark::State& state) {
  World& w = world();
  const evaluation::EvaluationContext ctx(*w.oct);
  const evaluation::VoxelSortingEvaluator ev(w.cam);
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(ev.evaluate(ctx, w.poses[i++ % w.poses.size()]).n_first);
}
BENCHMARK(BM_VoxelSortingOctomap)->Unit(benchmark::kMillisecond);

void BM_PerPixel(benchmark::State& state) {
  World& w = world();
  const evaluation::EvaluationContext ctx(*w.fast);
  const evaluation::PerPixelEvaluator ev(w.cam, static_cast<int>(state.range(0)));
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(ev.evaluate(ctx, w.poses[i++ % w.poses.size()]).n_first);
}
BENCHMARK(BM_PerPixel)->Arg(1)->Arg(4)->Unit(benchmark::kMillisecond);

void BM_TouchBound(benchmark::State& state) {
  World& w = world();
  std::size_t i = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(evaluation::frustumTouchBound(w.fast->explorationGrid(), w.cam, w.poses[i++ % w.poses.size()]));
}
BENCHMARK(BM_TouchBound)->Unit(benchmark::kMillisecond);

void BM_Context(benchmark::State& state) {
  World& w = world();
  for (auto _ : state) {
    const evaluation::EvaluationContext ctx(*w.fast);
    benchmark::DoNotOptimize(ctx.unknownCount());
  }
}
BENCHMARK(BM_Context)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

// Rays per second of a 640x480 depth render of shelf_cabinet from its start configuration.
//   BM_Render/threads:N/noise:B  the full DepthRenderer::render (rays, noise, cloud), N = 1 or all
//                         cores (0), B = axial noise on/off
//   BM_CastRays/threads:N RayCaster::castRays alone (Embree rtcIntersect16 packets)
//   BM_CastRay1           the same rays one rtcIntersect1 call at a time, single thread (baseline)
// items_per_second = rays.
#include <benchmark/benchmark.h>

#include <cstdlib>

#include "nbv/core/parallel.hpp"
#include "nbv/robot/robot_model.hpp"
#include "nbv/sensor_sim/depth_renderer.hpp"

using namespace nbv;

namespace {

struct Fixture {
  scene::Scene scene;
  std::unique_ptr<scene::RayCaster> caster;
  Isometry3 T_W_C;
  sensor::CameraIntrinsics intr = sensor::CameraIntrinsics::defaults();
  std::vector<Vec3f> dirs_W;

  Fixture() {
    if (!std::getenv("NBV_DATA_DIR")) setenv("NBV_DATA_DIR", NBV_SOURCE_DIR, 0);
    scene = scene::loadScene("shelf_cabinet");
    caster = std::make_unique<scene::RayCaster>(scene);
    const robot::RobotModel model(robot::loadRobotConfig(scene.robot.robot_file), scene.robot.T_W_B);
    T_W_C = model.cameraPose(Eigen::Map<const VectorX>(scene.robot.start_joints.data(), model.dof()));
    const Eigen::Matrix3f R = T_W_C.rotation().cast<float>();
    for (int v = 0; v < intr.height; ++v)
      for (int u = 0; u < intr.width; ++u) dirs_W.push_back(R * intr.pixelRay(u, v).normalized().cast<float>());
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

unsigned threadsArg(const benchmark::State& s) { return static_cast<unsigned>(s.range(0)); }

void BM_Render(benchmark::State& state) {
  Fixture& f = fixture();
  sensor_sim::DepthNoise noise;
  noise.enabled = state.range(1) != 0;
  const sensor_sim::DepthRenderer r(*f.caster, f.intr, noise, threadsArg(state));
  Rng rng(1);
  std::size_t points = 0;
  for (auto _ : state) {
    const auto frame = r.render(f.T_W_C, rng);
    points = frame.cloud.size();
    benchmark::DoNotOptimize(points);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(f.dirs_W.size()));
  state.counters["points"] = static_cast<double>(points);
  state.counters["threads"] = resolveThreadCount(threadsArg(state));
}

void BM_CastRays(benchmark::State& state) {
  Fixture& f = fixture();
  std::vector<float> t;
  for (auto _ : state) {
    f.caster->castRays(f.T_W_C.translation(), f.dirs_W, 0.0, 10.0, t, threadsArg(state));
    benchmark::DoNotOptimize(t.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(f.dirs_W.size()));
  state.counters["threads"] = resolveThreadCount(threadsArg(state));
}

void BM_CastRay1(benchmark::State& state) {
  Fixture& f = fixture();
  const Vec3 o = f.T_W_C.translation();
  for (auto _ : state) {
    std::size_t hits = 0;
    for (const auto& d : f.dirs_W) hits += f.caster->castRay(o, d.cast<double>(), 0.0, 10.0).has_value();
    benchmark::DoNotOptimize(hits);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(f.dirs_W.size()));
}

}  // namespace

// threads: 0 = all cores.
BENCHMARK(BM_Render)->ArgNames({"threads", "noise"})->Args({1, 1})->Args({0, 1})->Args({1, 0})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_CastRays)->ArgName("threads")->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_CastRay1)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();

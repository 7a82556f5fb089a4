// Planning benchmarks on a shelf_cabinet map built from rendered depth frames (docs/BENCHMARKS.md).
//   BM_IsValid/<backend>/<set>  CollisionChecker::isValid, ns per call, fast (ours) vs fcl (fcl::OcTree);
//                               set 0 = uniform random configurations, 1 = near the start pose
//                               (arm in front of the scene, where the planner spends its time)
//   BM_MapCollides/<backend>/<set>  the map part alone (no forward kinematics cost excluded, no self)
//   BM_BuildChecker/<backend>   snapshot of the map taken once per plan
//   BM_Plan/<backend>/<goal>    MotionPlanner::plan from the start pose; goal 0 = a typical move
//                               between views (camera moved > 0.3 m), 1 = a far one (> 0.8 m)
// The fixture prints the map's voxel counts and the fast/FCL agreement on the benchmark's
// configurations.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>

#include "nbv/map/occupancy_map.hpp"
#include "nbv/planning/collision_checker.hpp"
#include "nbv/planning/motion_planner.hpp"
#include "nbv/robot/robot_model.hpp"
#include "nbv/sensor_sim/depth_renderer.hpp"

using namespace nbv;

namespace {

const char* kBackends[] = {"fast", "fcl"};

struct Fixture {
  scene::Scene scene;
  std::unique_ptr<robot::RobotModel> robot;
  std::unique_ptr<map::OccupancyMap> map;
  VectorX start, goal, far_goal;
  std::vector<VectorX> uniform_qs, near_qs;

  Fixture() {
    if (!std::getenv("NBV_DATA_DIR")) setenv("NBV_DATA_DIR", NBV_SOURCE_DIR, 0);
    scene = scene::loadScene("shelf_cabinet");
    robot = std::make_unique<robot::RobotModel>(robot::loadRobotConfig(scene.robot.robot_file), scene.robot.T_W_B);
    start = Eigen::Map<const VectorX>(scene.robot.start_joints.data(), robot->dof());
    const scene::RayCaster caster(scene);
    const sensor_sim::DepthRenderer renderer(caster, sensor::CameraIntrinsics::defaults(), sensor_sim::DepthNoise{});
    map::MapConfig mc;  // defaults: fast backend, 0.04 m
    map = map::makeOccupancyMap(mc, scene.exploration_volume);
    // Four views: the start pose and the start pose panned left, right and raised.
    Rng rng(1);
    for (const VectorX& dq : {VectorX(VectorX::Zero(6)), VectorX((VectorX(6) << 0.35, 0, 0, 0, 0, 0).finished()),
                              VectorX((VectorX(6) << -0.35, 0, 0, 0, 0, 0).finished()),
                              VectorX((VectorX(6) << 0, 0.25, -0.3, 0.2, 0, 0).finished())}) {
      map->integrate(renderer.render(robot->cameraPose(start + dq), rng).cloud);
    }
    planning::CollisionConfig cc;
    const planning::CollisionChecker fast(*robot, *map, cc);
    Rng qr(2);
    for (int i = 0; i < 1000; ++i) uniform_qs.push_back(robot->randomConfiguration(qr));
    for (int i = 0; i < 1000; ++i) {
      VectorX q = start;
      for (int j = 0; j < robot->dof(); ++j) q[j] += qr.uniform(-0.6, 0.6);
      near_qs.push_back(q);
    }
    // A goal a typical view change away: valid, camera moved by at least 0.3 m.
    for (int i = 0; i < 10000; ++i) {
      VectorX q = start;
      for (int j = 0; j < robot->dof(); ++j) q[j] += qr.uniform(-0.8, 0.8);
      if (fast.isValid(q) && (robot->cameraPose(q).translation() - robot->cameraPose(start).translation()).norm() > 0.3) {
        goal = q;
        break;
      }
    }
    // A far goal: the camera on the other side of the scene (joint moves up to 1.5 rad).
    for (int i = 0; i < 20000; ++i) {
      VectorX q = start;
      for (int j = 0; j < robot->dof(); ++j) q[j] += qr.uniform(-1.5, 1.5);
      if (fast.isValid(q) && (robot->cameraPose(q).translation() - robot->cameraPose(start).translation()).norm() > 0.8) {
        far_goal = q;
        break;
      }
    }
    cc.backend = "fcl";
    const planning::CollisionChecker fcl(*robot, *map, cc);
    int same = 0, colliding = 0, total = 0;
    for (const auto* set : {&uniform_qs, &near_qs})
      for (const VectorX& q : *set) {
        const bool a = fast.isValid(q), b = fcl.isValid(q);
        same += a == b;
        colliding += !a;
        ++total;
      }
    const map::VolumeStats st = map->stats();
    std::fprintf(stderr,
                 "map: %zu exploration voxels (%zu occupied, %zu free, %zu unknown), %zu obstacle voxels in the "
                 "filter grid; start valid %d, goal found %d, far goal found %d; fast == fcl on %d/%d configurations (%d invalid)\n",
                 st.voxels, st.occupied, st.free, st.unknown, fast.obstacleVoxelCount(), fast.isValid(start),
                 goal.size() == robot->dof(), far_goal.size() == robot->dof(), same, total, colliding);
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

planning::CollisionConfig collisionConfig(int backend) {
  planning::CollisionConfig c;
  c.backend = kBackends[backend];
  return c;
}

void BM_IsValid(benchmark::State& state) {
  Fixture& f = fixture();
  const planning::CollisionChecker checker(*f.robot, *f.map, collisionConfig(static_cast<int>(state.range(0))));
  const auto& qs = state.range(1) == 0 ? f.uniform_qs : f.near_qs;
  std::size_t i = 0, valid = 0;
  for (auto _ : state) {
    valid += checker.isValid(qs[i]);
    i = (i + 1) % qs.size();
  }
  benchmark::DoNotOptimize(valid);
  state.SetLabel(kBackends[state.range(0)]);
  state.SetItemsProcessed(state.iterations());
}

void BM_MapCollides(benchmark::State& state) {
  Fixture& f = fixture();
  const planning::CollisionChecker checker(*f.robot, *f.map, collisionConfig(static_cast<int>(state.range(0))));
  const auto& qs = state.range(1) == 0 ? f.uniform_qs : f.near_qs;
  std::size_t i = 0, hits = 0;
  for (auto _ : state) {
    hits += checker.mapCollides(qs[i]);
    i = (i + 1) % qs.size();
  }
  benchmark::DoNotOptimize(hits);
  state.SetLabel(kBackends[state.range(0)]);
  state.SetItemsProcessed(state.iterations());
}

void BM_LinkPoses(benchmark::State& state) {
  Fixture& f = fixture();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(f.robot->linkPoses(f.near_qs[i]));
    i = (i + 1) % f.near_qs.size();
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_BuildChecker(benchmark::State& state) {
  Fixture& f = fixture();
  for (auto _ : state) {
    const planning::CollisionChecker checker(*f.robot, *f.map, collisionConfig(static_cast<int>(state.range(0))));
    benchmark::DoNotOptimize(checker.obstacleVoxelCount());
  }
  state.SetLabel(kBackends[state.range(0)]);
}

void BM_Plan(benchmark::State& state) {
  Fixture& f = fixture();
  const VectorX& goal = state.range(1) == 0 ? f.goal : f.far_goal;
  if (goal.size() != f.robot->dof()) {
    state.SkipWithError("no valid goal found");
    return;
  }
  planning::PlannerConfig pc;
  pc.collision = collisionConfig(static_cast<int>(state.range(0)));
  const planning::MotionPlanner planner(*f.robot, pc);
  std::uint64_t seed = 0, ok = 0, states = 0;
  for (auto _ : state) {
    const planning::PlanResult r = planner.plan(*f.map, f.start, goal, seed++);
    ok += r.ok();
    states += r.interpolated.size();
  }
  state.SetLabel(kBackends[state.range(0)]);
  state.counters["success_rate"] = static_cast<double>(ok) / static_cast<double>(state.iterations());
  state.counters["interpolated_states"] = static_cast<double>(states) / static_cast<double>(state.iterations());
}

}  // namespace

BENCHMARK(BM_IsValid)->ArgsProduct({{0, 1}, {0, 1}})->Unit(benchmark::kNanosecond);
BENCHMARK(BM_MapCollides)->ArgsProduct({{0, 1}, {0, 1}})->Unit(benchmark::kNanosecond);
BENCHMARK(BM_LinkPoses)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_BuildChecker)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Plan)->ArgsProduct({{0, 1}, {0, 1}})->Unit(benchmark::kMillisecond)->Iterations(20);
BENCHMARK_MAIN();

// Planning benchmarks on a shelf_cabinet map built from rendered depth frames (docs/BENCHMARKS.md).
//   BM_IsValid/<backend>/<set>  CollisionChecker::isValid, ns per call, fast (ours) vs fcl (fcl::OcTree,
//                               nbv::collision_reference);
//                               set 0 = uniform random configurations, 1 = near the start pose
//                               (arm in front of the scene, where the planner spends its time)
//   BM_MapCollides/<backend>/<set>  the map part alone (no forward kinematics cost excluded, no self)
//   BM_IsValidArm/<arm>/<set>   CollisionChecker::isValid (fast) of the FR3-class arm on the same map:
//                               arm 0 = its primitive twin (benchmarks/fr3_primitives.yaml: the
//                               cylinders the meshes were made of), 1 = robots/fr3.yaml (the URDF
//                               meshes' capsule cover); sets as above, near = around the start of
//                               scenes/fr3/shelf_cabinet.yaml
//   BM_BuildChecker/<backend>   snapshot of the map taken once per plan
//   BM_Plan/<backend>/<goal>    MotionPlanner::plan from the start pose; goal 0 = a typical move
//                               between views (camera moved > 0.3 m), 1 = a far one (> 0.8 m)
//   BM_PathQuality/<variant>    path length vs compute on seeded start/goal pairs (docs/PLANNING.md,
//                               "Path length"): joint and camera path length and plan time of each
//                               variant in kVariants; counters over the pairs whose straight segment
//                               is blocked. The first one run prints the per-plan table and the
//                               summaries (blocked and free pairs) to stderr.
// The fixture prints the map's voxel counts and the fast/FCL agreement on the benchmark's
// configurations.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>

#include "nbv/collision_reference/fcl_reference.hpp"
#include "nbv/map/occupancy_map.hpp"
#include "nbv/planning/collision_checker.hpp"
#include "nbv/planning/motion_planner.hpp"
#include "nbv/robot/robot_model.hpp"
#include "nbv/robot_meshes/robot_meshes.hpp"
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
    const planning::CollisionChecker fcl(*robot, *map, cc, collision_reference::fclMapReference());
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

/// The checker of kBackends[backend]: the fast test, or FCL's reference (tests and benchmarks only).
planning::CollisionChecker makeChecker(const Fixture& f, int backend) {
  const planning::CollisionConfig c;
  if (backend == 1) return planning::CollisionChecker(*f.robot, *f.map, c, collision_reference::fclMapReference());
  return planning::CollisionChecker(*f.robot, *f.map, c);
}

void BM_IsValid(benchmark::State& state) {
  Fixture& f = fixture();
  const planning::CollisionChecker checker = makeChecker(f, static_cast<int>(state.range(0)));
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
  const planning::CollisionChecker checker = makeChecker(f, static_cast<int>(state.range(0)));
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

/// The FR3-class arm with primitives (0) or its mesh cover (1), and configurations to check.
struct ArmFixture {
  std::unique_ptr<robot::RobotModel> robot;
  std::vector<VectorX> uniform_qs, near_qs;
};

const ArmFixture& armFixture(int arm) {
  static const std::array<ArmFixture, 2> fixtures = [] {
    std::array<ArmFixture, 2> out;
    robot_meshes::install();
    const scene::Scene fr3_scene = scene::loadScene(std::string(NBV_SOURCE_DIR) + "/scenes/fr3/shelf_cabinet.yaml");
    const std::string files[2] = {std::string(NBV_SOURCE_DIR) + "/benchmarks/fr3_primitives.yaml",
                                  fr3_scene.robot.robot_file};
    for (int a = 0; a < 2; ++a) {
      ArmFixture& f = out[static_cast<std::size_t>(a)];
      f.robot = std::make_unique<robot::RobotModel>(robot::loadRobotConfig(files[a]), fr3_scene.robot.T_W_B);
      const VectorX start = Eigen::Map<const VectorX>(fr3_scene.robot.start_joints.data(), f.robot->dof());
      Rng qr(2);  // the same configurations for both
      for (int i = 0; i < 1000; ++i) f.uniform_qs.push_back(f.robot->randomConfiguration(qr));
      for (int i = 0; i < 1000; ++i) {
        VectorX q = start;
        for (int j = 0; j < f.robot->dof(); ++j) q[j] += qr.uniform(-0.6, 0.6);
        f.near_qs.push_back(q.cwiseMax(f.robot->lowerLimits()).cwiseMin(f.robot->upperLimits()));
      }
      std::fprintf(stderr, "%s: %zu collision shapes (%zu from meshes)\n", files[a].c_str(),
                   f.robot->collisionShapes().size(),
                   static_cast<std::size_t>(std::count_if(f.robot->collisionShapes().begin(), f.robot->collisionShapes().end(),
                                                          [](const robot::CollisionShape& c) { return c.mesh >= 0; })));
    }
    return out;
  }();
  return fixtures[static_cast<std::size_t>(arm)];
}

void BM_IsValidArm(benchmark::State& state) {
  Fixture& f = fixture();
  const ArmFixture& arm = armFixture(static_cast<int>(state.range(0)));
  const planning::CollisionChecker checker(*arm.robot, *f.map, planning::CollisionConfig{});
  const auto& qs = state.range(1) == 0 ? arm.uniform_qs : arm.near_qs;
  std::size_t i = 0, valid = 0;
  for (auto _ : state) {
    valid += checker.isValid(qs[i]);
    i = (i + 1) % qs.size();
  }
  benchmark::DoNotOptimize(valid);
  state.SetLabel(state.range(0) == 0 ? "fr3 primitives" : "fr3 mesh cover");
  state.counters["valid_fraction"] = static_cast<double>(valid) / static_cast<double>(state.iterations());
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
    const planning::CollisionChecker checker = makeChecker(f, static_cast<int>(state.range(0)));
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
  const planning::MotionPlanner planner(*f.robot, planning::PlannerConfig{});
  std::uint64_t seed = 0, ok = 0, states = 0;
  for (auto _ : state) {
    // The snapshot inside the timing, as plan(map, ...) takes it.
    const planning::PlanResult r = planner.plan(makeChecker(f, static_cast<int>(state.range(0))), f.start, goal, seed++);
    ok += r.ok();
    states += r.interpolated.size();
  }
  state.SetLabel(kBackends[state.range(0)]);
  state.counters["success_rate"] = static_cast<double>(ok) / static_cast<double>(state.iterations());
  state.counters["interpolated_states"] = static_cast<double>(states) / static_cast<double>(state.iterations());
}

// ---- Path length: today's RRT-Connect + simplifyMax vs direct + shortcut to convergence vs the
// asymptotically optimal planners given the same compute (docs/PLANNING.md, "Path length").

/// Camera optical-centre path length (m) and joint-space L2 length (rad) of a dense path.
struct PathLengths {
  double joint_rad = 0, camera_m = 0;
};
PathLengths pathLengths(const robot::RobotModel& robot, const std::vector<VectorX>& qs) {
  PathLengths l;
  for (std::size_t i = 1; i < qs.size(); ++i) {
    l.joint_rad += (qs[i] - qs[i - 1]).norm();
    l.camera_m += (robot.cameraPose(qs[i]).translation() - robot.cameraPose(qs[i - 1]).translation()).norm();
  }
  return l;
}

struct Variant {
  const char* name;
  const char* planner;
  bool try_direct;
  int rounds;        // shortcut_rounds_max; -1 = simplify off (the planner's raw path)
  double tolerance;  // shortcut_tolerance
  double time_s;     // time_limit_s; 0 = the time (b) took on the same pair and seed
};
const Variant kVariants[] = {
    {"(a) rrt_connect + simplifyMax (before)", "rrt_connect", false, 0, 0.005, 3.0},
    {"(b) direct + rrt_connect + shortcut (default)", "rrt_connect", true, 20, 0.005, 3.0},
    {"(b') as (b), 100 rounds, tolerance 0", "rrt_connect", true, 100, 0, 3.0},
    {"(c) rrt_star, time of (b)", "rrt_star", true, -1, 0.005, 0},
    {"(c) bit_star, time of (b)", "bit_star", true, -1, 0.005, 0},
    {"(c) rrt_star, 1 s", "rrt_star", true, -1, 0.005, 1.0},
    {"(c) bit_star, 1 s", "bit_star", true, -1, 0.005, 1.0},
    {"(d) bit_star, time of (b), + shortcut", "bit_star", true, 20, 0.005, 0},
};
constexpr std::size_t kNumVariants = std::size(kVariants);
constexpr std::size_t kVariantB = 1;
constexpr int kBlockedPairs = 12, kFreePairs = 6, kSeeds = 3;

struct PlanOutcome {
  bool ok = false;
  PathLengths len;
  double time_s = 0;
  int rounds = 0;
};

struct PathQuality {
  std::vector<std::pair<VectorX, VectorX>> pairs;  // kBlockedPairs blocked ones, then kFreePairs free ones
  std::vector<double> straight_camera_m;
  std::vector<std::vector<PlanOutcome>> results;  // [variant][pair * kSeeds + seed]
  bool b_reproducible = true;
};

void printSummary(const PathQuality& pq, std::size_t first_pair, std::size_t end_pair, const char* title) {
  std::fprintf(stderr, "\n%s: %zu pairs x %d seeds\n", title, end_pair - first_pair, kSeeds);
  std::fprintf(stderr,
               "| variant | solved | joint rad | camera m | camera / straight | joint / (b) | camera / (b) | time ms "
               "(mean) | time ms (max) |\n|---|---|---|---|---|---|---|---|---|\n");
  const auto& rb = pq.results[kVariantB];
  for (std::size_t v = 0; v < kNumVariants; ++v) {
    double j = 0, cm = 0, ratio = 0, t = 0, tmax = 0, jb = 0, cb = 0;
    int solved = 0, both = 0, total = 0;
    for (std::size_t i = first_pair * kSeeds; i < end_pair * kSeeds; ++i) {
      const PlanOutcome& r = pq.results[v][i];
      ++total;
      t += r.time_s;
      tmax = std::max(tmax, r.time_s);
      if (!r.ok) continue;
      ++solved;
      j += r.len.joint_rad;
      cm += r.len.camera_m;
      ratio += r.len.camera_m / pq.straight_camera_m[i / kSeeds];
      if (rb[i].ok) {  // paired with (b): same pair and seed, both solved
        ++both;
        jb += r.len.joint_rad / rb[i].len.joint_rad;
        cb += r.len.camera_m / rb[i].len.camera_m;
      }
    }
    const double ns = std::max(1, solved), nb = std::max(1, both);
    std::fprintf(stderr, "| %s | %d/%d | %.2f | %.2f | %.2f | %.2f | %.2f | %.1f | %.1f |\n", kVariants[v].name, solved,
                 total, j / ns, cm / ns, ratio / ns, jb / nb, cb / nb, 1e3 * t / std::max(1, total), 1e3 * tmax);
  }
}

/// Start/goal pairs near the start pose (the arm in front of the shelf, where the views are), both
/// valid, the camera 0.3-1.0 m apart; first kBlockedPairs whose straight joint segment is blocked
/// (the planner and the shortcutting decide the path), then kFreePairs whose segment is free.
/// Seeded: the same set on every run. Each pair is planned with kSeeds seeds by every variant.
PathQuality& pathQuality() {
  static PathQuality q = [] {
    Fixture& f = fixture();
    PathQuality pq;
    const planning::PlannerConfig defaults;
    const planning::CollisionChecker checker(*f.robot, *f.map, defaults.collision);
    std::vector<std::pair<VectorX, VectorX>> free_pairs;
    std::vector<double> free_d;
    Rng rng(7);
    int tried = 0;
    while ((static_cast<int>(pq.pairs.size()) < kBlockedPairs || static_cast<int>(free_pairs.size()) < kFreePairs) &&
           tried < 200000) {
      ++tried;
      VectorX a = f.start, b = f.start;
      for (int j = 0; j < f.robot->dof(); ++j) {
        a[j] += rng.uniform(-0.8, 0.8);
        b[j] += rng.uniform(-0.8, 0.8);
      }
      if (!checker.isValid(a) || !checker.isValid(b)) continue;
      const double d = (f.robot->cameraPose(a).translation() - f.robot->cameraPose(b).translation()).norm();
      if (d < 0.3 || d > 1.0) continue;
      bool blocked = false;
      const int n = static_cast<int>(std::ceil((b - a).cwiseAbs().maxCoeff() / defaults.interpolation_step_rad));
      for (int k = 1; k < n && !blocked; ++k) blocked = !checker.isValid(a + (static_cast<double>(k) / n) * (b - a));
      if (blocked && static_cast<int>(pq.pairs.size()) < kBlockedPairs) {
        pq.pairs.emplace_back(a, b);
        pq.straight_camera_m.push_back(d);
      } else if (!blocked && static_cast<int>(free_pairs.size()) < kFreePairs) {
        free_pairs.emplace_back(a, b);
        free_d.push_back(d);
      }
    }
    pq.pairs.insert(pq.pairs.end(), free_pairs.begin(), free_pairs.end());
    pq.straight_camera_m.insert(pq.straight_camera_m.end(), free_d.begin(), free_d.end());
    pq.results.assign(kNumVariants, std::vector<PlanOutcome>(pq.pairs.size() * kSeeds));
    std::fprintf(stderr, "\npath quality: %zu pairs (%d tried)\n", pq.pairs.size(), tried);
    std::fprintf(stderr,
                 "| pair.seed | straight camera m | variant | ok | joint rad | camera m | time ms | rounds |\n");
    for (std::size_t p = 0; p < pq.pairs.size(); ++p)
      for (int s = 0; s < kSeeds; ++s)
        for (std::size_t v = 0; v < kNumVariants; ++v) {
          const Variant& var = kVariants[v];
          const std::size_t i = p * kSeeds + static_cast<std::size_t>(s);
          planning::PlannerConfig c;
          c.planner = var.planner;
          c.try_direct = var.try_direct;
          c.simplify = var.rounds >= 0;
          c.shortcut_rounds_max = std::max(var.rounds, 0);
          c.shortcut_tolerance = var.tolerance;
          c.time_limit_s = var.time_s > 0 ? var.time_s : std::max(1e-3, pq.results[kVariantB][i].time_s);
          const planning::MotionPlanner planner(*f.robot, c);
          const std::uint64_t seed = 100 + static_cast<std::uint64_t>(s);
          const planning::PlanResult r = planner.plan(checker, pq.pairs[p].first, pq.pairs[p].second, seed);
          PlanOutcome& out = pq.results[v][i];
          out.ok = r.ok();
          out.time_s = r.planning_time_s;
          out.rounds = r.shortcut_rounds;
          if (r.ok()) out.len = pathLengths(*f.robot, r.interpolated);
          if (v == kVariantB) {
            const planning::PlanResult again = planner.plan(checker, pq.pairs[p].first, pq.pairs[p].second, seed);
            pq.b_reproducible = pq.b_reproducible && again.waypoints == r.waypoints;
          }
          std::fprintf(stderr, "| %zu.%d | %.2f | %s | %d | %.2f | %.2f | %.1f | %d |%s\n", p, s,
                       pq.straight_camera_m[p], var.name, out.ok, out.len.joint_rad, out.len.camera_m,
                       1e3 * out.time_s, out.rounds,
                       r.ok() ? "" : (" " + std::string(planning::toString(r.status)) + ": " + r.message).c_str());
        }
    printSummary(pq, 0, kBlockedPairs, "straight segment blocked");
    printSummary(pq, kBlockedPairs, pq.pairs.size(), "straight segment free");
    std::fprintf(stderr, "(b) same seed, same path: %s\n", pq.b_reproducible ? "yes" : "NO");
    return pq;
  }();
  return q;
}

/// Counters over the blocked pairs; the tables are on stderr.
void BM_PathQuality(benchmark::State& state) {
  PathQuality& pq = pathQuality();
  const auto v = static_cast<std::size_t>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(pq.results[v].size());
  double j = 0, cm = 0, t = 0;
  int ok = 0;
  const std::size_t n = static_cast<std::size_t>(kBlockedPairs) * kSeeds;
  for (std::size_t i = 0; i < n; ++i) {
    const PlanOutcome& r = pq.results[v][i];
    ok += r.ok;
    t += r.time_s;
    if (r.ok) {
      j += r.len.joint_rad;
      cm += r.len.camera_m;
    }
  }
  state.SetLabel(kVariants[v].name);
  state.counters["success_rate"] = ok / static_cast<double>(n);
  state.counters["joint_rad"] = j / std::max(1, ok);
  state.counters["camera_m"] = cm / std::max(1, ok);
  state.counters["plan_ms"] = 1e3 * t / static_cast<double>(n);
  state.counters["reproducible"] = pq.b_reproducible;
}

}  // namespace

BENCHMARK(BM_IsValid)->ArgsProduct({{0, 1}, {0, 1}})->Unit(benchmark::kNanosecond);
BENCHMARK(BM_MapCollides)->ArgsProduct({{0, 1}, {0, 1}})->Unit(benchmark::kNanosecond);
BENCHMARK(BM_IsValidArm)->ArgsProduct({{0, 1}, {0, 1}})->Unit(benchmark::kNanosecond);
BENCHMARK(BM_LinkPoses)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_BuildChecker)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Plan)->ArgsProduct({{0, 1}, {0, 1}})->Unit(benchmark::kMillisecond)->Iterations(20);
BENCHMARK(BM_PathQuality)->DenseRange(0, static_cast<int>(kNumVariants) - 1)->Iterations(1);
BENCHMARK_MAIN();

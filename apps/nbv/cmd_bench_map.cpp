// `nbv bench map`: the fast map backend against OctoMap on the start view of a scene
// (docs/BENCHMARKS.md, map section). Only wiring: the measurements live in nbv::map.
#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "nbv/core/rng.hpp"
#include "nbv/map/benchmark.hpp"
#include "nbv/robot/robot_model.hpp"
#include "nbv/scene/ray_caster.hpp"
#include "nbv/scene/scene.hpp"
#include "nbv/sensor_sim/depth_renderer.hpp"

namespace nbv::cli {
namespace {

struct BenchMapOptions {
  std::string scene = scene::kDefaultScene;
  int repeat = 5;
  std::vector<double> resolutions{0.01, 0.02, 0.04};
  unsigned threads = 0;
  std::uint64_t seed = 1;
  bool json = false;
};

void run(const BenchMapOptions& o) {
  const scene::Scene sc = scene::loadScene(o.scene);
  const robot::RobotModel arm(robot::loadRobotConfig(sc.robot.robot_file), sc.robot.T_W_B);
  VectorX q(static_cast<Eigen::Index>(sc.robot.start_joints.size()));
  for (std::size_t i = 0; i < sc.robot.start_joints.size(); ++i) q[static_cast<Eigen::Index>(i)] = sc.robot.start_joints[i];
  const Isometry3 T_W_C = arm.cameraPose(q);
  const scene::RayCaster caster(sc);
  const sensor_sim::DepthRenderer renderer(caster, sensor::CameraIntrinsics::defaults(), sensor_sim::DepthNoise{});
  Rng rng(o.seed);
  const sensor_sim::Frame frame = renderer.render(T_W_C, rng);

  map::MapBenchOptions mo;
  mo.resolutions_m = o.resolutions;
  mo.repeat = o.repeat;
  mo.threads = o.threads;
  const auto rows = map::runMapBenchmarks(frame.cloud, sc.exploration_volume, mo);

  if (o.json) {
    for (const auto& r : rows) {
      nlohmann::json j{{"case", r.case_name}, {"resolution_m", r.resolution_m}, {"impl", r.impl}};
      if (r.case_name == "integrate" || r.case_name == "integrate_far") {
        j["ms"] = r.median;
        j["cpu_ms"] = r.cpu_median_ms;
        j["agreement"] = r.agreement.value_or(0.0);
      } else if (r.case_name == "walk_steps") {
        j["rays"] = r.rays;
        j["keys"] = r.keys;
      } else {
        j["ns_per_voxel"] = r.median;
      }
      std::cout << j.dump() << "\n";
    }
    return;
  }
  // How many of them lie beyond the filter volume (the integrate_far rows run only when some do).
  map::MapConfig probe_cfg;
  probe_cfg.resolution_m = o.resolutions.empty() ? 0.04 : o.resolutions.front();
  const std::size_t far = map::makeOccupancyMap(probe_cfg, sc.exploration_volume)->integrate(frame.cloud).far_points_carved;
  std::printf("scene %s, start view: %zu points (%zu beyond the filter volume), camera %s\n", sc.name.c_str(),
              frame.cloud.size(), far, formatPose(T_W_C).c_str());
  std::printf("%-13s %6s %-24s %12s %10s %11s %10s\n", "case", "res_m", "impl", "median", "vs_octomap", "agreement",
              "cpu_ms");
  // Each implementation against OctoMap in the same mode: fast_discretize against
  // insertPointCloud with discretize on, everything else against discretize off.
  // integrate_far: against the octomap backend under carve in the same discretize mode.
  double base = 0, base_cpu = 0, disc_base = 0, disc_base_cpu = 0;
  for (const auto& r : rows) {
    if (r.case_name == "walk_steps") {
      std::printf("%-13s %6.3f %-24s %9zu rays, %zu keys\n", r.case_name.c_str(), r.resolution_m, r.impl.c_str(), r.rays,
                  r.keys);
      continue;
    }
    if (r.impl == "octomap" || r.impl == "octomap_search" || r.impl == "octomap_carve")
      base = r.median, base_cpu = r.cpu_median_ms;
    if (r.impl == "octomap_discretize" || r.impl == "octomap_carve_discretize")
      disc_base = r.median, disc_base_cpu = r.cpu_median_ms;
    const bool disc = r.impl == "fast_discretize" || r.impl == "fast_carve_discretize" || r.impl == "fast_drop_discretize";
    const double b = disc ? disc_base : base, b_cpu = disc ? disc_base_cpu : base_cpu;
    const bool integrate = r.case_name == "integrate" || r.case_name == "integrate_far";
    const char* unit = integrate ? "ms" : "ns/voxel";
    char ratio[32] = "";
    if (r.case_name != "cluster" && r.median > 0) std::snprintf(ratio, sizeof ratio, "%.1fx", b / r.median);
    char agree[32] = "";
    if (r.agreement) std::snprintf(agree, sizeof agree, "%.6f", *r.agreement);
    char cpu[48] = "";
    if (integrate && r.cpu_median_ms > 0)
      std::snprintf(cpu, sizeof cpu, "%.1f (%.1fx)", r.cpu_median_ms, b_cpu / r.cpu_median_ms);
    std::printf("%-13s %6.3f %-24s %9.3f %-2s %10s %11s %s\n", r.case_name.c_str(), r.resolution_m, r.impl.c_str(),
                r.median, unit, ratio, agree, cpu);
  }
}

}  // namespace

void registerBenchMap(CLI::App& bench) {
  auto opts = std::make_shared<BenchMapOptions>();
  auto* cmd = bench.add_subcommand("map", "fast map backend vs OctoMap: integrate a 640x480 frame, unknown scan, clustering");
  cmd->add_option("--scene", opts->scene, "built-in scene name or scene file")->capture_default_str();
  cmd->add_option("--repeat", opts->repeat, "repetitions per measurement (median reported)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--resolutions", opts->resolutions, "voxel sizes in metres")
      ->check(CLI::Range(0.001, 1.0))
      ->capture_default_str();
  cmd->add_option("--threads", opts->threads, "fast backend threads (0 = all cores)")->capture_default_str();
  cmd->add_option("--seed", opts->seed, "depth noise seed")->capture_default_str();
  cmd->add_flag("--json", opts->json, "one JSON object per line");
  cmd->callback([opts]() { run(*opts); });
}

}  // namespace nbv::cli

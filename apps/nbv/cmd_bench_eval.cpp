// `nbv bench eval`: the view-evaluation benchmarks of docs/BENCHMARKS.md, side by side in one run
// on the same poses: voxel sorting (Algorithm 1) on the fast map, the same algorithm on an
// octomap::OcTree map, the per-pixel reference, and the frustum-touch lower bound; plus a whole
// sample + evaluate iteration. Wiring and timing only.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <ctime>
#include <cstdio>
#include <iostream>
#include <numeric>

#include "commands.hpp"
#include "nbv/core/look_at.hpp"
#include "nbv/core/error.hpp"
#include "nbv/core/parallel.hpp"
#include "nbv/core/timer.hpp"
#include "nbv/evaluation/metrics.hpp"
#include "nbv/evaluation/view_evaluator.hpp"
#include "nbv/map/clusters.hpp"
#include "nbv/robot/robot_model.hpp"
#include "nbv/scene/ray_caster.hpp"
#include "nbv/scene/scene.hpp"
#include "nbv/sensor_sim/depth_renderer.hpp"
#include "nbv/views/view_sampler.hpp"

namespace nbv::cli {
namespace {

struct BenchEvalOptions {
  std::string scene = scene::kDefaultScene;
  std::vector<double> resolutions{0.04, 0.02};
  int poses = 150;
  int per_pixel_poses = 0;  // 0 = all poses
  int reps = 3;
  unsigned threads = 0;
  std::uint64_t seed = 1;
  bool json = false;
  bool metrics = false;   // also time the metric evaluators (docs/STRATEGIES.md) on the same poses
  int metric_stride = 1;  // their pixel_stride
};

/// CPU time of the calling thread in ms: the machine is shared, so wall time of a single-threaded
/// loop would include time spent waiting for a core.
double threadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct ImplResult {
  std::string impl;
  double ms_per_pose = 0, steps_per_pose = 0, rays_per_pose = 0;
  std::size_t poses = 0;
  bool agrees = true;  // same expected set as voxel_sorting (octomap impl only)
};

/// Work of one timed call: ray-traversal steps and rays (for the touch bound: voxels, no rays).
struct Work {
  std::size_t steps = 0, rays = 0;
};
Work workOf(const evaluation::ViewEvaluation& e) { return Work{e.ray_steps, e.rays_cast}; }

template <typename Fn>
ImplResult timePoses(const std::string& impl, std::size_t n, const Fn& fn) {
  ImplResult r;
  r.impl = impl;
  r.poses = n;
  std::vector<double> ms;
  double steps = 0, rays = 0;
  if (n > 0) fn(0);  // warm-up: thread-local scratch, caches
  for (std::size_t i = 0; i < n; ++i) {
    const double t0 = threadCpuMs();
    const Work w = fn(i);
    ms.push_back(threadCpuMs() - t0);
    steps += static_cast<double>(w.steps);
    rays += static_cast<double>(w.rays);
  }
  r.ms_per_pose = median(ms);
  r.steps_per_pose = n ? steps / static_cast<double>(n) : 0;
  r.rays_per_pose = n ? rays / static_cast<double>(n) : 0;
  return r;
}

void run(const BenchEvalOptions& o) {
  if (o.poses < 1) throw InputError("", "--poses", "must be >= 1");
  if (o.reps < 1) throw InputError("", "--reps", "must be >= 1");
  const scene::Scene sc = scene::loadScene(o.scene);
  const scene::RayCaster caster(sc);
  const robot::RobotModel robot(robot::loadRobotConfig(sc.robot.robot_file), sc.robot.T_W_B);
  VectorX q0(static_cast<Eigen::Index>(sc.robot.start_joints.size()));
  for (std::size_t i = 0; i < sc.robot.start_joints.size(); ++i) q0[static_cast<Eigen::Index>(i)] = sc.robot.start_joints[i];
  const sensor::CameraIntrinsics cam = sensor::CameraIntrinsics::defaults();
  sensor_sim::DepthNoise noise;
  noise.enabled = false;
  const sensor_sim::DepthRenderer renderer(caster, cam, noise, o.threads);

  // The "mid" map: the start view plus three fixed views from the front, left and right.
  const Vec3 c = sc.exploration_volume.center();
  const Vec3 base = sc.robot.T_W_B.translation();
  std::vector<Isometry3> mid_views{robot.cameraPose(q0), lookAt(base + Vec3(0.3, -0.6, 1.3), c),
                                   lookAt(base + Vec3(0.3, 0.6, 1.3), c), lookAt(base + Vec3(0.25, 0.0, 0.6), c)};
  std::vector<PointCloud> clouds;
  for (std::size_t k = 0; k < mid_views.size(); ++k) {
    Rng r(o.seed + k);
    clouds.push_back(renderer.render(mid_views[k], r).cloud);
  }

  views::SamplingConfig scfg;
  scfg.n_candidates = o.poses;
  scfg.threads = o.threads;
  const unsigned threads = resolveThreadCount(o.threads);

  std::size_t sink = 0;
  if (!o.json)
    std::printf("%-6s %-5s %5s %12s %12s %12s %12s | %10s %10s %10s %12s\n", "res_mm", "map", "poses", "voxel_sort",
                "vs_octomap", "per_pixel", "touch_bound", "pp/vs", "oct/vs", "vs/touch", "iteration_ms");
  for (double res : o.resolutions) {
    for (const char* kind : {"empty", "mid"}) {
      map::MapConfig mc;
      mc.resolution_m = res;
      mc.threads = o.threads;
      mc.discretize = false;  // the same mid map as the tables of docs/BENCHMARKS.md
      mc.backend = "fast";
      auto fast = map::makeOccupancyMap(mc, sc.exploration_volume);
      mc.backend = "octomap";
      auto oct = map::makeOccupancyMap(mc, sc.exploration_volume);
      if (std::string(kind) == "mid")
        for (const PointCloud& pc : clouds) {
          fast->integrate(pc);
          oct->integrate(pc);
        }

      // Candidate poses: the real sampler on this map, so the poses are the loop's.
      const auto clusters = map::clusterUnknown(fast->unknownVoxels(), fast->explorationGrid());
      Rng rng(o.seed);
      const views::SamplingResult sampled = views::sampleViews(*fast, clusters, robot, cam, q0, scfg, rng);
      std::vector<Isometry3> poses;
      for (const auto& cand : sampled.candidates) poses.push_back(cand.T_W_C);
      if (poses.empty()) throw RunError("bench eval: the sampler found no candidate on the " + std::string(kind) + " map");

      const evaluation::EvaluationContext cf(*fast), co(*oct);
      const evaluation::VoxelSortingEvaluator vs(cam);
      const evaluation::PerPixelEvaluator pp(cam, 1);
      std::vector<std::size_t> expected(poses.size());
      std::vector<ImplResult> res_rows;
      res_rows.push_back(timePoses("voxel_sorting", poses.size(), [&](std::size_t i) {
        const auto e = vs.evaluate(cf, poses[i]);
        expected[i] = e.expected();
        return workOf(e);
      }));
      bool agree = true;
      res_rows.push_back(timePoses("voxel_sorting_octomap", poses.size(), [&](std::size_t i) {
        const auto e = vs.evaluate(co, poses[i]);
        agree = agree && e.expected() == expected[i];
        return workOf(e);
      }));
      res_rows.back().agrees = agree;
      const std::size_t npp = o.per_pixel_poses > 0 ? std::min<std::size_t>(poses.size(), o.per_pixel_poses) : poses.size();
      res_rows.push_back(timePoses("per_pixel", npp, [&](std::size_t i) { return workOf(pp.evaluate(cf, poses[i])); }));
      res_rows.push_back(timePoses("voxel_touch_bound", poses.size(), [&](std::size_t i) {
        sink += evaluation::frustumTouchBound(fast->explorationGrid(), cam, poses[i]);
        return Work{fast->explorationGrid().count(), 0};
      }));
      // Voxel sorting on exactly the per-pixel subset, for an apples-to-apples ratio.
      const ImplResult vs_sub = timePoses("voxel_sorting", npp, [&](std::size_t i) { return workOf(vs.evaluate(cf, poses[i])); });

      // The metric evaluators on the per-pixel subset: counts (the per-pixel walk) plus the metric
      // walk, and the context with the layers each needs, built once per iteration.
      if (o.metrics) {
        for (const evaluation::EvaluatorEntry& entry : evaluation::evaluators().entries()) {
          if (!entry.has_metric) continue;
          const std::string& type = entry.name;
          const evaluation::MetricEvaluator me(*evaluation::metricFromType(type), cam, o.metric_stride);
          std::vector<double> ctx_ms;
          for (int r = 0; r < o.reps; ++r) {
            const double t0 = threadCpuMs();
            const evaluation::EvaluationContext probe(*fast, me.needs());
            ctx_ms.push_back(threadCpuMs() - t0);
          }
          const evaluation::EvaluationContext cm(*fast, me.needs());
          const ImplResult mr = timePoses(type, npp, [&](std::size_t i) { return workOf(me.evaluate(cm, poses[i])); });
          if (o.json) {
            std::cout << nlohmann::json{{"case", "metric"}, {"resolution_m", res}, {"map", kind}, {"impl", type},
                                        {"pixel_stride", o.metric_stride}, {"ms_per_pose", mr.ms_per_pose},
                                        {"context_ms", median(ctx_ms)}, {"steps_per_pose", mr.steps_per_pose},
                                        {"poses", mr.poses}}
                             .dump()
                      << "\n";
          } else {
            std::printf("%-6.0f %-5s metric %-8s stride %d: %9.3f ms/pose (%5.2fx per_pixel, %6.1fx voxel_sort), context +%.1f ms\n",
                        res * 1000, kind, type.c_str(), o.metric_stride, mr.ms_per_pose, mr.ms_per_pose / res_rows[2].ms_per_pose,
                        mr.ms_per_pose / vs_sub.ms_per_pose, median(ctx_ms));
          }
        }
      }

      // A whole iteration: clusters, sampling and the evaluation of every candidate, all cores.
      std::vector<double> it_ms, it_cpu_ms;
      for (int r = 0; r < o.reps; ++r) {
        Stopwatch sw;
        std::clock_t c0 = std::clock();
        const auto cl = map::clusterUnknown(fast->unknownVoxels(), fast->explorationGrid());
        Rng rr(o.seed + 100 + static_cast<std::uint64_t>(r));
        const views::SamplingResult s = views::sampleViews(*fast, cl, robot, cam, q0, scfg, rr);
        std::vector<Isometry3> ps;
        for (const auto& cand : s.candidates) ps.push_back(cand.T_W_C);
        const evaluation::EvaluationContext ctx(*fast);
        const auto ev = evaluation::evaluateAll(vs, ctx, ps, o.threads);
        it_ms.push_back(sw.elapsedMs());
        it_cpu_ms.push_back(1e3 * static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
        sink += ev.size();
      }
      const double iteration_ms = median(it_ms), iteration_cpu_ms = median(it_cpu_ms);

      if (o.json) {
        for (const ImplResult& r : res_rows) {
          nlohmann::json j{{"case", "evaluate"}, {"resolution_m", res}, {"map", kind}, {"impl", r.impl},
                           {"ms_per_pose", r.ms_per_pose}, {"steps_per_pose", r.steps_per_pose},
                           {"rays_per_pose", r.rays_per_pose}, {"poses", r.poses}};
          if (r.impl == "voxel_sorting_octomap") j["matches_voxel_sorting"] = r.agrees;
          std::cout << j.dump() << "\n";
        }
        std::cout << nlohmann::json{{"case", "iteration"}, {"resolution_m", res}, {"map", kind}, {"ms", iteration_ms}, {"cpu_ms", iteration_cpu_ms},
                                    {"poses", poses.size()}, {"threads", threads}}
                         .dump()
                  << "\n";
      } else {
        std::printf("%-6.0f %-5s %5zu %12.3f %12.3f %12.3f %12.3f | %9.0fx %9.1fx %9.2fx %12.1f%s\n", res * 1000, kind,
                    poses.size(), res_rows[0].ms_per_pose, res_rows[1].ms_per_pose, res_rows[2].ms_per_pose,
                    res_rows[3].ms_per_pose, res_rows[2].ms_per_pose / vs_sub.ms_per_pose,
                    res_rows[1].ms_per_pose / res_rows[0].ms_per_pose, res_rows[0].ms_per_pose / res_rows[3].ms_per_pose,
                    iteration_ms, agree ? "" : "  (octomap result differs!)");
        std::printf("       steps/pose: voxel_sort %.0f (%.0f rays), per_pixel %.0f; touch bound voxels %.0f; iteration "
                    "CPU %.1f ms\n",
                    res_rows[0].steps_per_pose, res_rows[0].rays_per_pose, res_rows[2].steps_per_pose,
                    res_rows[3].steps_per_pose, iteration_cpu_ms);
      }
      std::fflush(stdout);
    }
  }
  if (!o.json)
    std::printf("ms per pose: median thread CPU time, one thread; iteration: clusters + sample + evaluate, %u threads, "
                "wall (CPU in the line below)\n",
                threads);
  if (sink == 42) std::printf("\n");  // keeps the touch-bound loop from being optimised away
}

}  // namespace

void registerBenchEval(CLI::App& bench) {
  auto o = std::make_shared<BenchEvalOptions>();
  CLI::App* cmd = bench.add_subcommand("eval", "view evaluation: voxel sorting vs octomap vs per-pixel vs lower bound");
  cmd->add_option("--scene", o->scene, "scene")->capture_default_str();
  cmd->add_option("--resolutions", o->resolutions, "map resolutions in metres")->capture_default_str();
  cmd->add_option("--poses", o->poses, "candidates per case (sampled by the real sampler)")->capture_default_str();
  cmd->add_option("--per-pixel-poses", o->per_pixel_poses, "evaluate per_pixel on only the first N poses (0 = all)")
      ->capture_default_str();
  cmd->add_option("--reps", o->reps, "repetitions of the iteration case")->capture_default_str();
  cmd->add_option("--threads", o->threads, "threads for the iteration case and rendering (0 = all cores)")
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "sampling seed")->capture_default_str();
  cmd->add_flag("--json", o->json, "one JSON object per line");
  cmd->add_flag("--metrics", o->metrics, "also time the metric evaluators (oa ... frontier) on the per-pixel poses");
  cmd->add_option("--metric-stride", o->metric_stride, "pixel_stride of the metric evaluators")->capture_default_str();
  cmd->callback([o] { run(*o); });
}

}  // namespace nbv::cli

// `nbv bench scale`: how a whole exploration's cost grows with resolution and volume (issue 14,
// docs/BENCHMARKS.md). Each case is one `nbv explore` in a child process (oracle and report off),
// so its wall time and peak memory (the child's ru_maxrss) are its own; the time per stage comes
// from the run's summary.json. Log-log slopes fit how each cost grows with 1/resolution and with
// the exploration volume. scripts/bench_scale.sh turns the JSON into the doc's table and plot.
#include <spdlog/spdlog.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <thread>

#include "commands.hpp"
#include "nbv/core/atomic_file.hpp"
#include "nbv/core/error.hpp"
#include "nbv/scene/generate.hpp"
#include "nbv/simulation/run_config.hpp"

namespace nbv::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct BenchScaleOptions {
  /// SCENE@RESOLUTION_M; SCENE "room" is the generated room cell.
  std::vector<std::string> cases{"shelf_cabinet@0.04", "shelf_cabinet@0.02", "shelf_cabinet@0.01", "room@0.04",
                                 "room@0.02"};
  std::string config;
  std::uint64_t seed = 1;
  std::uint64_t room_seed = 1;
  int room_objects = 30;
  std::string json_file;
  std::string work_dir;
  /// > 1: every case runs twice, exact and with evaluation.coarse_factor this (side by side).
  int coarse_factor = 1;
  bool coarse_check = false;  ///< evaluation.coarse_check in the coarse runs
  int repeats = 1;            ///< runs per case and variant; the row holds the median wall time's
};

// The stages of IterationRecord, as summary.json per_iteration names them.
const std::pair<const char*, const char*> kStages[] = {{"sample_ms", "sample"},   {"eval_ms", "evaluate"},
                                                       {"plan_ms", "plan"},       {"move_ms", "move"},
                                                       {"capture_ms", "capture"}, {"integrate_ms", "integrate"},
                                                       {"between_ms", "checkpoint"}};

struct ChildResult {
  int exit_code = -1;
  double wall_s = 0;
  double peak_rss_mb = 0;
};

/// Runs this executable with `args`, output to `log`; wall time and the child's peak RSS.
ChildResult runChild(const std::vector<std::string>& args, const std::string& log) {
  std::vector<char*> argv;
  static char exe[] = "/proc/self/exe";
  argv.push_back(exe);
  std::vector<std::string> copy = args;
  for (auto& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("bench scale: fork failed");
  if (pid == 0) {
    FILE* f = std::freopen(log.c_str(), "w", stdout);
    if (f) dup2(fileno(stdout), STDERR_FILENO);
    execv(exe, argv.data());
    _exit(127);
  }
  int status = 0;
  struct rusage ru {};
  if (wait4(pid, &status, 0, &ru) != pid) throw std::runtime_error("bench scale: wait4 failed");
  ChildResult r;
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.peak_rss_mb = static_cast<double>(ru.ru_maxrss) / 1024.0;  // kilobytes on Linux
  return r;
}

/// Least-squares slope of log(y) over log(x); NaN with fewer than two usable points.
double logLogSlope(const std::vector<std::pair<double, double>>& xy) {
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (const auto& [x, y] : xy) {
    if (!(x > 0) || !(y > 0)) continue;
    const double lx = std::log(x), ly = std::log(y);
    n += 1, sx += lx, sy += ly, sxx += lx * lx, sxy += lx * ly;
  }
  const double d = n * sxx - sx * sx;
  if (n < 2 || std::abs(d) < 1e-12) return std::nan("");
  return (n * sxy - sx * sy) / d;
}

json runCase(const BenchScaleOptions& o, const std::string& spec, const fs::path& work, const simulation::RunConfig& base,
             std::map<std::string, std::string>& scene_files, int coarse_factor, int repeat) {
  const auto at = spec.find('@');
  if (at == std::string::npos) throw InputError("--case", "", "expected SCENE@RESOLUTION_M, got '" + spec + "'");
  const std::string scene = spec.substr(0, at);
  double res = 0;
  try {
    res = std::stod(spec.substr(at + 1));
  } catch (const std::exception&) {
    throw InputError("--case", "", "resolution of '" + spec + "' is not a number");
  }
  // A scene file is named by its stem in the table, a built-in scene by its name.
  const std::string name = fs::path(scene).extension() == ".yaml" ? fs::path(scene).stem().string() : scene;
  std::string scene_arg = scene;
  if (scene == "room") {
    if (!scene_files.count(scene)) {
      scene::ClutterOptions co;
      co.layout = scene::ClutterLayout::Room;
      co.objects = o.room_objects;
      const fs::path f = work / ("room_" + std::to_string(o.room_seed) + ".yaml");
      std::ofstream(f) << scene::generateClutterScene(o.room_seed, co);
      scene_files[scene] = f.string();
    }
    scene_arg = scene_files[scene];
  }
  simulation::RunConfig cfg = base;
  cfg.exploration.map.resolution_m = res;
  cfg.exploration.evaluation.coarse_factor = coarse_factor;
  if (coarse_factor > 1) cfg.exploration.evaluation.coarse_check = o.coarse_check;
  const std::string tag = name + "_" + std::to_string(static_cast<int>(std::lround(res * 1000))) + "mm" +
                          (coarse_factor > 1 ? "_coarse" + std::to_string(coarse_factor) : "") +
                          (repeat > 0 ? "_r" + std::to_string(repeat) : "");
  const fs::path cfg_file = work / (tag + ".yaml"), out = work / tag;
  std::ofstream(cfg_file) << simulation::toYaml(cfg);
  fs::remove_all(out);
  std::fprintf(stderr, "bench scale: %s at %g mm ...\n", name.c_str(), res * 1000);
  const ChildResult child = runChild({"explore", "--scene", scene_arg, "--config", cfg_file.string(), "--seed",
                                      std::to_string(o.seed), "--no-oracle", "--no-report", "--quiet", "--out", out.string()},
                                     (work / (tag + ".log")).string());
  json row{{"scene", name}, {"scene_file", scene_arg}, {"resolution_m", res}, {"coarse_factor", coarse_factor},
           {"exit_code", child.exit_code},
           {"wall_s", child.wall_s}, {"peak_rss_mb", child.peak_rss_mb}, {"run_dir", out.string()}};
  std::ifstream in(out / "summary.json");
  if (!in) {
    row["status"] = "no summary.json";
    return row;
  }
  const json s = json::parse(in, nullptr, false);
  if (s.is_discarded()) {
    row["status"] = "unreadable summary.json";
    return row;
  }
  row["status"] = s.value("status", "");
  row["stop_reason"] = s.value("stop_reason", "");
  row["iterations"] = s.value("iterations", 0);
  row["views"] = s.value("views", 0);
  row["known_fraction"] = s.value("known_fraction", 0.0);
  row["loop_s"] = s.value("total_time_s", 0.0);
  row["exploration_volume_m3"] = s.value("exploration_volume_m3", 0.0);
  row["exploration_voxels"] = s.contains("grid") ? s["grid"].value("count", 0) : 0;
  if (s.contains("filter_volume")) {
    const json& f = s["filter_volume"];
    double voxels = 1;
    for (int a = 0; a < 3; ++a) voxels *= std::round((f["max"][a].get<double>() - f["min"][a].get<double>()) / res);
    row["filter_voxels"] = voxels;
  }
  json stages = json::object();
  int frames = 0, checked = 0, agreed = 0;
  for (const auto& [key, stage] : kStages) stages[stage] = 0.0;
  for (const auto& it : s.value("per_iteration", json::array())) {
    for (const auto& [key, stage] : kStages)
      if (it.contains(key) && it[key].is_number()) stages[stage] = stages[stage].get<double>() + it[key].get<double>() / 1000;
    frames += it.value("frames_integrated", 0);
    if (it.contains("coarse_agreed") && it["coarse_agreed"].is_boolean()) {
      ++checked;
      agreed += it["coarse_agreed"].get<bool>();
    }
  }
  row["stages_s"] = stages;
  row["frames"] = frames;
  if (checked) row["coarse_agreement"] = {{"checked", checked}, {"agreed", agreed}};
  return row;
}

json fits(const json& rows) {
  std::vector<std::string> costs{"wall_s", "loop_s", "peak_rss_mb"};
  for (const auto& [key, name] : kStages) costs.push_back(std::string("stages_s.") + name);
  auto cost = [](const json& r, const std::string& c) {
    if (c.rfind("stages_s.", 0) == 0) return r.contains("stages_s") ? r["stages_s"].value(c.substr(9), 0.0) : 0.0;
    return r.value(c, 0.0);
  };
  json out = json::array();
  std::map<std::string, std::vector<const json*>> by_scene;
  std::map<double, std::vector<const json*>> by_res;
  for (const auto& r : rows) {
    // The growth of the exact evaluation; the coarse runs sit beside it in the table.
    if (r.value("status", "") != "ok" || r.value("coarse_factor", 1) != 1) continue;
    by_scene[r["scene"].get<std::string>()].push_back(&r);
    by_res[r["resolution_m"].get<double>()].push_back(&r);
  }
  // Against 1/resolution (voxels per metre) within a scene.
  for (const auto& [scene, rs] : by_scene)
    for (const auto& c : costs) {
      std::vector<std::pair<double, double>> xy;
      for (const json* r : rs) xy.emplace_back(1.0 / (*r)["resolution_m"].get<double>(), cost(*r, c));
      const double k = logLogSlope(xy);
      if (std::isfinite(k)) out.push_back({{"cost", c}, {"against", "1/resolution"}, {"scene", scene}, {"points", xy.size()}, {"slope", k}});
    }
  // Against the exploration volume at one resolution.
  for (const auto& [res, rs] : by_res)
    for (const auto& c : costs) {
      std::vector<std::pair<double, double>> xy;
      for (const json* r : rs) xy.emplace_back((*r).value("exploration_volume_m3", 0.0), cost(*r, c));
      const double k = logLogSlope(xy);
      if (std::isfinite(k))
        out.push_back({{"cost", c}, {"against", "volume"}, {"resolution_m", res}, {"points", xy.size()}, {"slope", k}});
    }
  return out;
}

void run(const BenchScaleOptions& o) {
  const simulation::RunConfig base =
      o.config.empty() ? simulation::parseRunConfig("", "defaults") : simulation::loadRunConfig(o.config);
  const bool temp = o.work_dir.empty();
  const fs::path work = temp ? fs::temp_directory_path() / ("nbv_bench_scale_" + std::to_string(::getpid())) : fs::path(o.work_dir);
  fs::create_directories(work);
  std::map<std::string, std::string> scene_files;
  json rows = json::array();
  std::string cpu;
  {
    std::ifstream ci("/proc/cpuinfo");
    for (std::string line; cpu.empty() && std::getline(ci, line);)
      if (line.rfind("model name", 0) == 0) cpu = line.substr(line.find(':') + 2);
  }
  json doc;
  // Written after every case, so the cases measured so far survive an interrupted benchmark.
  const auto save = [&] {
    doc = {{"format", "nbv-bench-scale/1"},
           {"seed", o.seed},
           {"room", {{"seed", o.room_seed}, {"objects", o.room_objects}}},
           {"config", o.config.empty() ? "defaults" : o.config},
           {"machine", {{"cores", std::thread::hardware_concurrency()}, {"cpu", cpu}}},
           {"cases", rows},
           {"fits", fits(rows)}};
    if (o.json_file.empty()) return;
    writeFileAtomically(o.json_file, doc.dump(2) + "\n");
  };
  std::vector<int> factors{1};
  if (o.coarse_factor > 1) factors.push_back(o.coarse_factor);
  for (const auto& spec : o.cases)
    for (int factor : factors) {
      // The median wall time's run of `repeats` (the others under "repeats_wall_s").
      std::vector<json> runs;
      for (int r = 0; r < o.repeats; ++r) runs.push_back(runCase(o, spec, work, base, scene_files, factor, o.repeats > 1 ? r + 1 : 0));
      std::vector<double> walls;
      for (const json& r : runs) walls.push_back(r["wall_s"].get<double>());
      std::sort(runs.begin(), runs.end(), [](const json& a, const json& b) { return a["wall_s"].get<double>() < b["wall_s"].get<double>(); });
      json row = runs[runs.size() / 2];
      if (o.repeats > 1) row["repeats_wall_s"] = walls;
      rows.push_back(row);
      save();
    }
  if (temp) fs::remove_all(work);

  std::printf("%-14s %6s %3s %9s %5s %8s %8s %8s %8s %8s %8s %8s %9s %7s %9s %6s\n", "scene", "res_mm", "cf", "voxels", "views",
              "wall_s", "sample", "eval", "plan", "move", "capture", "integr", "peak_MB", "known", "agree", "status");
  for (const auto& r : rows) {
    const json st = r.value("stages_s", json::object());
    std::string agree = "-";
    if (r.contains("coarse_agreement"))
      agree = std::to_string(r["coarse_agreement"]["agreed"].get<int>()) + "/" + std::to_string(r["coarse_agreement"]["checked"].get<int>());
    std::printf("%-14s %6.0f %3d %9.0f %5d %8.1f %8.1f %8.1f %8.1f %8.1f %8.1f %8.1f %9.0f %7.4f %9s %6s\n", r["scene"].get<std::string>().c_str(),
                r["resolution_m"].get<double>() * 1000, r.value("coarse_factor", 1), r.value("exploration_voxels", 0.0), r.value("views", 0),
                r["wall_s"].get<double>(), st.value("sample", 0.0), st.value("evaluate", 0.0), st.value("plan", 0.0),
                st.value("move", 0.0), st.value("capture", 0.0), st.value("integrate", 0.0), r["peak_rss_mb"].get<double>(),
                r.value("known_fraction", 0.0), agree.c_str(), r.value("status", "?").c_str());
  }
  for (const auto& f : doc["fits"])
    if (f["cost"] == "wall_s" || f["cost"] == "peak_rss_mb")
      std::printf("fit: %s ~ %s^%.2f (%s, %d points)\n", f["cost"].get<std::string>().c_str(),
                  f["against"].get<std::string>().c_str(), f["slope"].get<double>(),
                  f.contains("scene") ? f["scene"].get<std::string>().c_str()
                                      : (std::to_string(f["resolution_m"].get<double>() * 1000) + " mm").c_str(),
                  f["points"].get<int>());
  if (!o.json_file.empty()) std::printf("wrote %s\n", o.json_file.c_str());
  for (const auto& r : rows)
    if (r.value("status", "") != "ok") throw std::runtime_error("bench scale: a case did not finish: " + r.dump());
}

}  // namespace

void registerBenchScale(CLI::App& bench) {
  auto o = std::make_shared<BenchScaleOptions>();
  auto* cmd = bench.add_subcommand("scale", "explore wall time, time per stage and peak memory over resolutions and volumes");
  cmd->add_option("--case", o->cases, "SCENE@RESOLUTION_M, repeatable (SCENE 'room': the generated room cell)")
      ->capture_default_str();
  cmd->add_option("--config", o->config, "base run configuration (default: the built-in defaults)");
  cmd->add_option("--seed", o->seed, "exploration seed")->capture_default_str();
  cmd->add_option("--room-seed", o->room_seed, "seed of the generated room cell")->capture_default_str();
  cmd->add_option("--room-objects", o->room_objects, "objects in the room cell (1-80)")->capture_default_str();
  cmd->add_option("--json", o->json_file, "write the results (cases, stage times, fits) to this JSON file");
  cmd->add_option("--coarse-factor", o->coarse_factor,
                  "also run every case with evaluation.coarse_factor this (> 1), beside the exact evaluation")
      ->check(CLI::Range(1, 16));
  cmd->add_flag("--coarse-check", o->coarse_check,
                "the coarse runs also evaluate every candidate exactly and count the iterations whose first view agrees");
  cmd->add_option("--repeats", o->repeats, "runs per case (and variant); the table shows the median wall time's")
      ->check(CLI::Range(1, 100));
  cmd->add_option("--work-dir", o->work_dir, "keep the runs, configs and logs here (default: a temporary directory, removed)");
  cmd->callback([o] {
    try {
      run(*o);
    } catch (const InputError& e) {
      std::cerr << "error: " << e.what() << "\n";
      throw CLI::RuntimeError(kBadInput);
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << "\n";
      throw CLI::RuntimeError(kRunFailed);
    }
  });
}

}  // namespace nbv::cli

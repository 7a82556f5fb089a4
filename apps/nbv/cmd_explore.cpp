// `nbv explore`: the product's main job. Wires the simulator (scene, camera, arm, judges) to the
// exploration loop and the run writer; no algorithm lives here.
#include <spdlog/spdlog.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <regex>
#include <set>

#include "commands.hpp"
#include "nbv/core/error.hpp"
#include "nbv/core/timer.hpp"
#include "nbv/exploration/explorer.hpp"
#include "nbv/io/checkpoint.hpp"
#include "nbv/simulation/run_config.hpp"
#include "nbv/io/run_writer.hpp"
#include "nbv/judge/collision_judge.hpp"
#include "nbv/robot/robot_model.hpp"
#include "nbv/scene/ray_caster.hpp"
#include "nbv/scene/scene.hpp"
#include "nbv/sensor_sim/depth_renderer.hpp"
#include "nbv/simulation/coverage_oracle.hpp"
#include "nbv/simulation/oracle_cache.hpp"
#include "nbv/simulation/simulated_robot.hpp"
#include "nbv/report/report.hpp"

namespace nbv::cli {
namespace {

/// Progress on a terminal: one line rewritten in place; otherwise plain log lines.
class ProgressPrinter : public exploration::ExplorationObserver {
 public:
  explicit ProgressPrinter(bool tty) : tty_(tty) {}
  void onStart(const map::OccupancyMap& map, const Isometry3&) override {
    known_ = map.stats().knownFraction();
    print(-1, "start");
  }
  void onStage(int iteration, const char* stage) override { print(iteration, stage); }
  void onIteration(const exploration::IterationRecord& r, const map::OccupancyMap&) override {
    known_ = r.stats_after.knownFraction();
    best_ = r.best_score;
    if (!tty_)
      std::printf("iteration %d: best score %.5f, known %.1f%%, %zu candidates, plan attempts %d, "
                  "times sample %.0f eval %.0f plan %.0f capture %.0f integrate %.0f ms\n",
                  r.iteration, r.best_score, 100 * known_, r.candidates.size(), r.plan_attempts, r.sample_ms,
                  r.eval_ms, r.plan_ms, r.capture_ms, r.integrate_ms);
    std::fflush(stdout);
  }
  void onFinish(const exploration::RunSummary& s, const map::OccupancyMap&) override {
    if (tty_) std::printf("\n");
    std::printf("finished: %s after %d views (%d iterations), known %.1f%%, pose distance %.2f m, "
                "camera path %.2f m, %.1f s\n",
                exploration::toString(s.stop_reason), s.views, s.iterations, 100 * s.final_stats.knownFraction(),
                s.pose_distance_m, s.camera_path_m, s.total_time_s);
    std::fflush(stdout);
  }

 private:
  void print(int iteration, const char* stage) {
    if (tty_) {
      std::printf("\r\033[Kiteration %d | known %5.1f%% | best score %.5f | %s", iteration, 100 * known_, best_, stage);
    } else if (iteration < 0) {
      std::printf("start: known %.1f%%\n", 100 * known_);
    }
    std::fflush(stdout);
  }
  bool tty_;
  double known_ = 0, best_ = 0;
};

struct ExploreOptions {
  std::string scene = scene::kDefaultScene;
  std::string config;
  std::optional<std::uint64_t> seed;
  std::string out;
  std::string resume;
  bool quiet = false;
  bool no_oracle = false;
  bool no_oracle_cache = false;
  std::string cache_dir;
  bool no_report = false;
  bool print_config = false;
};

// SIGINT/SIGTERM: the first asks the loop to stop at its next safe point (between stages, never
// during a map update or a motion), the second exits at once. A signal handler can reach nothing
// but process-wide state, so this is the CLI's only global; the library has none.
std::atomic<exploration::Explorer*> g_explorer{nullptr};
volatile std::sig_atomic_t g_signal = 0;

extern "C" void onStopSignal(int sig) {
  if (g_signal != 0) _exit(128 + sig);
  g_signal = sig;
  if (exploration::Explorer* e = g_explorer.load()) e->requestStop();
}

/// Installs the handlers for its lifetime and points them at one explorer.
class StopSignals {
 public:
  explicit StopSignals(exploration::Explorer& e) {
    g_signal = 0;
    g_explorer.store(&e);
    struct sigaction sa {};
    sa.sa_handler = onStopSignal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
  }
  ~StopSignals() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
    g_explorer.store(nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
  /// 128 + the signal that stopped the run (130 SIGINT, 143 SIGTERM), 0 when none did.
  static int exitCode() { return g_signal ? 128 + g_signal : 0; }

 private:
  struct sigaction old_int_ {}, old_term_ {};
};

/// The code that computes a coverage oracle, for its cache key: the executable's bytes and every
/// shared library mapped into the process (path, size, modification time), so a rebuild or an
/// upgraded library gives new keys.
std::string codeVersion() {
  std::string v = "exe " + simulation::fileDigest("/proc/self/exe");
  std::ifstream maps("/proc/self/maps");
  std::set<std::string> libs;
  for (std::string line; std::getline(maps, line);) {
    const auto slash = line.find('/');
    if (slash != std::string::npos && line.find(".so", slash) != std::string::npos) libs.insert(line.substr(slash));
  }
  for (const auto& lib : libs) {
    std::error_code ec;
    const auto size = std::filesystem::file_size(lib, ec);
    const auto mtime = std::filesystem::last_write_time(lib, ec).time_since_epoch().count();
    v += "\n" + lib + " " + std::to_string(size) + " " + std::to_string(mtime);
  }
  return v;
}

/// What --resume reads from an interrupted (or killed) run directory.
struct ResumeInput {
  simulation::RunConfig config;
  std::string scene_file;
  io::Checkpoint checkpoint;
  nlohmann::json summary;  ///< summary.json as the interrupted run left it
};

/// The first key path (dotted) at which two JSON values differ, e.g. "sampling.n_candidates";
/// nullopt when they are equal.
std::optional<std::string> firstDifference(const nlohmann::json& a, const nlohmann::json& b, const std::string& at = "") {
  if (a.is_object() && b.is_object()) {
    for (const auto& [key, value] : a.items()) {
      const std::string path = at.empty() ? key : at + "." + key;
      if (!b.contains(key)) return path;
      if (auto d = firstDifference(value, b.at(key), path)) return d;
    }
    for (const auto& [key, value] : b.items())
      if (!a.contains(key)) return at.empty() ? key : at + "." + key;
    return std::nullopt;
  }
  if (a != b) return at.empty() ? std::string("(whole value)") : at;
  return std::nullopt;
}

/// A resumed run must be the run that began: the config.yaml it wrote at its start (which the
/// user may have edited since) and the world must be what summary.json recorded then.
void checkResumedRunIsUnchanged(const std::string& dir, const ResumeInput& r, const nlohmann::json& config_now,
                                const std::string& world_now) {
  const std::string config_file = (std::filesystem::path(dir) / "config.yaml").string();
  const nlohmann::json& config_then = r.summary.value("config", nlohmann::json());
  if (auto key = firstDifference(config_then, config_now)) {
    auto at = [&](const nlohmann::json& j) {
      const nlohmann::json::json_pointer ptr("/" + std::regex_replace(*key, std::regex("\\."), "/"));
      return j.contains(ptr) ? j.at(ptr).dump() : std::string("(absent)");
    };
    throw InputError(config_file, *key, "changed since the run started (was " + at(config_then) + ", now " +
                                            at(config_now) + "); --resume continues only the run as it began");
  }
  const std::string world_then = r.summary.value("world_sha256", "");
  if (world_then.empty())
    throw InputError((std::filesystem::path(dir) / "summary.json").string(), "world_sha256",
                     "missing: the run records no digest of its scene and robot, so its world cannot be checked");
  if (world_then != world_now)
    throw InputError(r.scene_file, "", "the scene or its robot changed since the run started (world_sha256 " +
                                          world_then.substr(0, 12) + "... then, " + world_now.substr(0, 12) +
                                          "... now); --resume continues only the run as it began");
}

ResumeInput readResume(const std::string& dir) {
  const std::string summary_file = (std::filesystem::path(dir) / "summary.json").string();
  std::ifstream in(summary_file);
  if (!in) throw InputError(summary_file, "", "not a run directory to resume (no summary.json)");
  nlohmann::json summary;
  try {
    summary = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(summary_file, "", std::string("not valid JSON: ") + e.what());
  }
  const std::string status = summary.value("status", "");
  if (status != "running" && status != "interrupted")
    throw InputError(summary_file, "status", "the run is '" + status + "', only an interrupted or killed run resumes");
  ResumeInput r;
  r.config = simulation::loadRunConfig((std::filesystem::path(dir) / "config.yaml").string());
  r.scene_file = summary.value("scene_file", "");
  if (r.scene_file.empty()) throw InputError(summary_file, "scene_file", "missing");
  r.checkpoint = io::loadCheckpoint(dir);
  r.summary = std::move(summary);
  return r;
}

int runExplore(const ExploreOptions& o) {
  const bool tty = !o.quiet && isatty(fileno(stdout));
  if (o.quiet) spdlog::set_level(spdlog::level::err);
  Stopwatch setup;
  const bool resuming = !o.resume.empty();

  // Bad input is reported before anything is written, except that a given --out still gets a
  // summary.json saying what was wrong (never the run being resumed: it keeps what it had).
  const std::string out_dir = resuming ? o.resume : o.out.empty() ? "runs/explore" : o.out;
  std::unique_ptr<io::RunWriter> writer;
  try {
    if (resuming && (!o.config.empty() || o.seed || !o.out.empty() || o.scene != scene::kDefaultScene))
      throw InputError("--resume", "", "continues the run with its own scene, config, seed and directory; "
                                       "drop --scene, --config, --seed and --out");
    // Coverage judged for half a run is no figure: a resumed run keeps the oracle choice it began with.
    if (resuming && o.no_oracle)
      throw InputError("--resume", "--no-oracle", "continues the run with its own coverage oracle choice; drop --no-oracle");
    std::optional<ResumeInput> resume;
    if (resuming) resume = readResume(o.resume);
    simulation::RunConfig cfg = resume            ? resume->config
                                : o.config.empty() ? simulation::parseRunConfig("", "defaults")
                                                   : simulation::loadRunConfig(o.config);
    if (o.seed) cfg.exploration.seed = *o.seed;
    if (o.print_config) {
      std::cout << simulation::toYaml(cfg);
      return kOk;
    }
    const scene::Scene sc = scene::loadScene(resume ? resume->scene_file : o.scene);
    const robot::RobotConfig robot_config = robot::loadRobotConfig(sc.robot.robot_file);
    const robot::RobotModel robot(robot_config, sc.robot.T_W_B);
    scene::checkStartJoints(sc, robot.dof());
    const VectorX q0 = Eigen::Map<const VectorX>(sc.robot.start_joints.data(), robot.dof());
    if (!robot.withinLimits(q0)) throw InputError(sc.file, "robot.start_joints", "outside the joint limits");

    const std::string world_digest = simulation::worldDigest(sc, robot_config);
    if (resume) checkResumedRunIsUnchanged(o.resume, *resume, simulation::toJson(cfg), world_digest);

    const scene::RayCaster caster(sc);
    const sensor_sim::DepthRenderer renderer(caster, cfg.exploration.camera, cfg.noise, 0,
                                             cfg.exploration.sensor.clearsNoReturn());
    const judge::CollisionJudge judge(sc, robot);
    if (auto link = judge.collidingLink(q0))
      throw InputError(sc.file, "robot.start_joints", "the start configuration collides with the scene (" + *link + ")");

    std::optional<simulation::CoverageOracle> oracle;
    // A resumed run was judged by the oracle when its start recorded observable voxels.
    const bool use_oracle = resume ? resume->summary.value("observable_voxels", 0) > 0 : cfg.oracle_enabled && !o.no_oracle;
    if (use_oracle) {
      Stopwatch sw;
      const std::string cache_dir = o.no_oracle_cache ? "" : o.cache_dir.empty() ? simulation::defaultCacheDir() : o.cache_dir;
      std::string key;
      if (!cache_dir.empty()) {
        simulation::OracleInputs in;
        in.scene = &sc;
        in.robot = &robot_config;
        in.judge_padding_m = 0;  // the judge above
        in.camera = cfg.exploration.camera;
        in.map = cfg.exploration.map;
        in.volume = sc.exploration_volume;
        in.oracle = cfg.oracle;
        in.code_version = codeVersion();
        key = simulation::oracleCacheKey(in);
      }
      auto cached = simulation::loadOrComputeOracle(key, cache_dir, [&] {
        if (!o.quiet) std::printf("coverage oracle: sensing the true scene from %d reachable poses...\n", cfg.oracle.n_poses);
        return simulation::CoverageOracle::compute(caster, robot, judge, cfg.exploration.camera, cfg.exploration.map,
                                                   sc.exploration_volume, cfg.oracle);
      });
      oracle = std::move(cached.oracle);
      if (!o.quiet)
        std::printf("coverage oracle: %zu observable voxels from %zu poses (%.1f s%s)\n", oracle->observableCount(),
                    oracle->posesUsed(), sw.elapsedS(), cached.from_cache ? ", cached" : "");
    }

    // The simulator's own state in a checkpoint: where the arm is, how many frames the camera
    // took (its noise is seeded per frame) and the collisions the judge saw before.
    VectorX q_start = q0;
    std::size_t frames_before = 0;
    int collisions_before = 0;
    if (resume) {
      const nlohmann::json& fe = resume->checkpoint.front_end;
      try {
        const auto q = fe.at("arm_joints").get<std::vector<double>>();
        if (static_cast<int>(q.size()) != robot.dof()) throw InputError("arm_joints has the wrong size");
        q_start = Eigen::Map<const VectorX>(q.data(), robot.dof());
        frames_before = fe.at("frames_captured").get<std::size_t>();
        collisions_before = fe.at("collisions").get<int>();
      } catch (const std::exception& e) {
        throw InputError(o.resume, "checkpoint/state.json front_end", e.what());
      }
    }
    simulation::SimulatedArm arm(robot, q_start, &judge);
    simulation::SimulatedCamera camera(renderer, robot, arm, Rng(cfg.exploration.seed).fork(99).seed());
    camera.resumeAfter(frames_before);

    io::RunMetadata meta{sc.name, sc.file, cfg.exploration.seed, simulation::toJson(cfg), simulation::toYaml(cfg),
                         world_digest};
    io::RunJudges judges;
    judges.collisions = [&arm, collisions_before] { return collisions_before + static_cast<int>(arm.collisions().size()); };
    if (oracle) {
      judges.observable_known_fraction = [&oracle](const map::OccupancyMap& m) {
        return oracle->observableKnownFraction(m);
      };
      judges.observable_voxels = oracle->observableCount();
    }
    writer = resume ? std::make_unique<io::RunWriter>(out_dir, meta, judges, resume->checkpoint.writer)
                    : std::make_unique<io::RunWriter>(out_dir, meta, judges);

    exploration::Explorer explorer(cfg.exploration, robot, sc.exploration_volume, camera, arm);
    ProgressPrinter progress(tty);
    std::vector<exploration::ExplorationObserver*> observers{writer.get()};
    if (!o.quiet) observers.push_back(&progress);
    exploration::ObserverList all(observers);
    auto checkpoint = [&] {
      const VectorX q = arm.joints();
      const nlohmann::json front_end = {{"arm_joints", std::vector<double>(q.data(), q.data() + q.size())},
                                        {"frames_captured", camera.framesCaptured()},
                                        {"collisions", judges.collisions()}};
      io::saveCheckpoint(out_dir, explorer.state(), explorer.map(), front_end, writer->state());
    };

    exploration::StopReason reason = exploration::StopReason::None;
    exploration::RunSummary summary;
    {
      const StopSignals signals(explorer);
      if (resume) {
        explorer.resume(resume->checkpoint.loop,
                        map::loadOccupancyMap(resume->checkpoint.map_file, cfg.exploration.map, sc.exploration_volume));
        if (!o.quiet) std::printf("resumed %s after iteration %d\n", out_dir.c_str(), resume->checkpoint.loop.summary.iterations);
      } else {
        reason = explorer.start(&all);
      }
      // After every completed iteration the run can be resumed from disk (--resume). An interrupted
      // step completed nothing, so the checkpoint before it is already the run's state.
      if (reason == exploration::StopReason::None) checkpoint();
      while (reason == exploration::StopReason::None) {
        reason = explorer.step(&all);
        if (reason == exploration::StopReason::None) checkpoint();
      }
      summary = explorer.finish(reason, &all);
    }

    // One line per contiguous run of colliding states, not one per state.
    const auto& hits = arm.collisions();
    for (std::size_t i = 0; i < hits.size(); ++i) {
      if (i > 0 && hits[i].path_index == hits[i - 1].path_index + 1 && hits[i].link == hits[i - 1].link) continue;
      std::size_t n = 1;
      while (i + n < hits.size() && hits[i + n].path_index == hits[i + n - 1].path_index + 1) ++n;
      spdlog::error("ground-truth collision: {} touched {} for {} interpolated state(s) from waypoint {}", hits[i].link,
                    hits[i].object, n, hits[i].path_index);
    }
    // A report that could not be written is in summary.json and the exit code, never silent.
    bool report_failed = false;
    if (!o.no_report) {
      try {
        report::writeReport(out_dir);
      } catch (const std::exception& e) {
        spdlog::error("report: {}", e.what());
        writer->writeReportFailure(e.what());
        report_failed = true;
      }
    }
    if (!o.quiet) std::printf("wrote %s\n", out_dir.c_str());
    if (summary.stop_reason == exploration::StopReason::Interrupted) {
      if (!o.quiet) std::printf("interrupted: resume with nbv explore --resume %s\n", out_dir.c_str());
      return StopSignals::exitCode() ? StopSignals::exitCode() : kRunFailed;
    }
    const bool failed = exploration::isFailure(summary.stop_reason) || judges.collisions() > 0 || report_failed;
    return failed ? kRunFailed : kOk;
  } catch (const InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    try {
      // An explicit --out always ends with a summary.json saying what went wrong.
      if (!writer && !o.out.empty()) writer = std::make_unique<io::RunWriter>(out_dir, io::RunMetadata{}, io::RunJudges{});
      if (writer && !resuming) writer->writeFailure(std::string("bad input: ") + e.what());
    } catch (const std::exception&) {
    }
    return kBadInput;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    if (writer && !resuming) writer->writeFailure(e.what());
    return kRunFailed;
  }
}

}  // namespace

void registerExplore(CLI::App& app) {
  auto opts = std::make_shared<ExploreOptions>();
  auto* cmd = app.add_subcommand("explore", "explore a scene autonomously (simulation) and write a run directory");
  cmd->add_option("--scene", opts->scene, "built-in scene name or scene YAML file")->capture_default_str();
  cmd->add_option("--config", opts->config, "run configuration YAML (see configs/default.yaml)");
  cmd->add_option("--seed", opts->seed, "random seed (overrides the config's seed)");
  cmd->add_option("--out", opts->out, "output directory (default runs/explore)");
  cmd->add_option("--resume", opts->resume,
                  "continue an interrupted run directory from its last completed iteration (its own scene, config and seed)");
  cmd->add_flag("--quiet", opts->quiet, "print nothing but errors");
  cmd->add_flag("--no-oracle", opts->no_oracle, "skip the coverage oracle (no observable_known_fraction)");
  cmd->add_flag("--no-oracle-cache", opts->no_oracle_cache, "compute the coverage oracle even when a cached one exists, and store nothing");
  cmd->add_option("--cache-dir", opts->cache_dir,
                  "where cached coverage oracles live (default $NBV_CACHE_DIR, else $XDG_CACHE_HOME/nbv-explorer, "
                  "else ~/.cache/nbv-explorer)");
  cmd->add_flag("--no-report", opts->no_report, "do not write report.html");
  cmd->add_flag("--print-config", opts->print_config, "print the effective configuration (YAML) and exit");
  cmd->callback([opts] {
    const int rc = runExplore(*opts);
    if (rc != kOk) throw CLI::RuntimeError(rc);
  });
}

}  // namespace nbv::cli

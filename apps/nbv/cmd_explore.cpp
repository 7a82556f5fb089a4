// `nbv explore`: the product's main job. Wires the simulator (scene, camera, arm, judges) to the
// exploration loop and the run writer; no algorithm lives here.
#include <spdlog/spdlog.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <iostream>

#include "commands.hpp"
#include "nbv/core/error.hpp"
#include "nbv/exploration/explorer.hpp"
#include "nbv/io/run_directory.hpp"
#include "nbv/io/run_writer.hpp"
#include "nbv/report/report.hpp"
#include "nbv/simulation/oracle_cache.hpp"
#include "nbv/simulation/simulated_run.hpp"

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

int runExplore(const ExploreOptions& o) {
  const bool tty = !o.quiet && isatty(fileno(stdout));
  if (o.quiet) spdlog::set_level(spdlog::level::err);
  const bool resuming = !o.resume.empty();

  // Bad input is reported before anything is written, except that a given --out still gets a
  // summary.json saying what was wrong (never the run being resumed: it keeps what it had).
  const std::string out_dir = resuming ? o.resume : o.out.empty() ? "runs/explore" : o.out;
  std::unique_ptr<simulation::SimulatedRun> run;
  try {
    if (resuming && (!o.config.empty() || o.seed || !o.out.empty() || o.scene != scene::kDefaultScene))
      throw InputError("--resume", "", "continues the run with its own scene, config, seed and directory; "
                                       "drop --scene, --config, --seed and --out");
    // Coverage judged for half a run is no figure: a resumed run keeps the oracle choice it began with.
    if (resuming && o.no_oracle)
      throw InputError("--resume", "--no-oracle", "continues the run with its own coverage oracle choice; drop --no-oracle");
    simulation::OracleOptions oracle;
    oracle.cache_dir = o.no_oracle_cache ? "" : o.cache_dir.empty() ? simulation::defaultCacheDir() : o.cache_dir;
    if (!o.quiet) oracle.log = [](const std::string& line) { std::printf("%s\n", line.c_str()); };
    if (resuming) {
      const io::ResumableRun resumable = io::openForResume(o.resume);
      if (o.print_config) {
        std::cout << simulation::toYaml(simulation::loadRunConfig(resumable.config_file));
        return kOk;
      }
      run = std::make_unique<simulation::SimulatedRun>(resumable, oracle);
    } else {
      simulation::SimulatedRunOptions opts;
      opts.config = o.config.empty() ? simulation::parseRunConfig("", "defaults") : simulation::loadRunConfig(o.config);
      if (o.seed) opts.config.exploration.seed = *o.seed;
      if (o.print_config) {
        std::cout << simulation::toYaml(opts.config);
        return kOk;
      }
      opts.scene = o.scene;
      opts.out_dir = out_dir;
      opts.oracle = !o.no_oracle;
      opts.oracle_options = oracle;
      run = std::make_unique<simulation::SimulatedRun>(opts);
    }

    ProgressPrinter progress(tty);
    exploration::RunSummary summary;
    {
      const StopSignals signals(run->explorer());
      if (resuming && !o.quiet)
        std::printf("resumed %s after iteration %d\n", out_dir.c_str(), run->explorer().state().summary.iterations);
      summary = run->run(o.quiet ? nullptr : &progress);
    }
    for (const std::string& line : run->collisionSummary()) spdlog::error("ground-truth collision: {}", line);

    // A report that could not be written is in summary.json and the exit code, never silent.
    bool report_failed = false;
    if (!o.no_report) {
      try {
        report::writeReport(out_dir);
      } catch (const std::exception& e) {
        spdlog::error("report: {}", e.what());
        run->writer().writeReportFailure(e.what());
        report_failed = true;
      }
    }
    if (!o.quiet) std::printf("wrote %s\n", out_dir.c_str());
    if (summary.stop_reason == exploration::StopReason::Interrupted) {
      if (!o.quiet) std::printf("interrupted: resume with nbv explore --resume %s\n", out_dir.c_str());
      return StopSignals::exitCode() ? StopSignals::exitCode() : kRunFailed;
    }
    const bool failed = exploration::isFailure(summary.stop_reason) || run->collisions() > 0 || report_failed;
    return failed ? kRunFailed : kOk;
  } catch (const InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    const std::string message = std::string("bad input: ") + e.what();
    try {
      // An explicit --out always ends with a summary.json saying what went wrong.
      if (run && !resuming) run->writer().writeFailure(message);
      else if (!resuming && !o.out.empty()) io::RunWriter(out_dir, io::RunMetadata{}, io::RunJudges{}).writeFailure(message);
    } catch (const std::exception&) {
    }
    return kBadInput;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    if (run && !resuming) run->writer().writeFailure(e.what());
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

// `nbv explore`: the product's main job. Wires the simulator (scene, camera, arm, judges) to the
// exploration loop and the run writer; no algorithm lives here.
#include <spdlog/spdlog.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>
#include <memory>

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
  std::string place;  // --place FILE
  bool print_config = false;
  bool force = false;
};

// SIGINT/SIGTERM: the first asks the loop to stop at its next safe point (between stages, never
// during a map update or a motion; during the set-up, at the oracle's next batch), the second
// exits at once. A signal handler can reach nothing but process-wide state, so this is the CLI's
// only global; the library has none.
std::atomic<exploration::Explorer*> g_explorer{nullptr};
volatile std::sig_atomic_t g_signal = 0;
volatile std::sig_atomic_t g_signals = 0;  // how many came (the test hook waits for a count)

extern "C" void onStopSignal(int sig) {
  if (g_signal != 0) _exit(128 + sig);
  g_signal = sig;
  g_signals = g_signals + 1;
  if (exploration::Explorer* e = g_explorer.load()) e->requestStop();
}

/// Installs the handlers for its lifetime, from before the set-up on; attach() points them at
/// the loop once it exists (a signal that came during the set-up stops it at its first boundary).
class StopSignals {
 public:
  StopSignals() {
    g_signal = 0;
    g_signals = 0;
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
  void attach(exploration::Explorer& e) {
    g_explorer.store(&e);
    if (g_signal != 0) e.requestStop();
  }
  static bool requested() { return g_signal != 0; }
  /// 128 + the signal that stopped the run (130 SIGINT, 143 SIGTERM), 0 when none did.
  static int exitCode() { return g_signal ? 128 + g_signal : 0; }

 private:
  struct sigaction old_int_ {}, old_term_ {};
};

/// Test hook, read only here and only for the signal tests (docs/RELIABILITY.md):
/// NBV_TEST_HOLD=ITERATION:STAGE:SIGNALS holds the run once, when iteration ITERATION reaches the
/// stage boundary STAGE ("sample", "evaluate", "plan", "move"; or "oracle" with ITERATION 0: the
/// set-up's first stop check, inside the coverage oracle's computation when it is computed),
/// until SIGNALS signals have come (at most 60 s). It says so on
/// stderr ("test hook: holding at ..."), so that a test sends its signals while the loop is known
/// to stand at that boundary. Unset: nothing.
class TestHold : public exploration::ExplorationObserver {
 public:
  TestHold() {
    const char* v = std::getenv("NBV_TEST_HOLD");
    if (!v || !*v) return;
    char stage[32] = {};
    if (std::sscanf(v, "%d:%31[a-z]:%d", &iteration_, stage, &signals_) != 3)
      throw InputError("NBV_TEST_HOLD", "", std::string("expected ITERATION:STAGE:SIGNALS, got '") + v + "'");
    stage_ = stage;
  }
  void onStage(int iteration, const char* stage) override { hold(iteration, stage); }
  /// The oracle's stop check: holds there once when asked to.
  void atOracle() { hold(0, "oracle"); }

 private:
  void hold(int iteration, const char* stage) {
    if (done_ || stage_.empty() || iteration != iteration_ || stage_ != stage) return;
    done_ = true;
    std::fprintf(stderr, "test hook: holding at iteration %d, stage %s, until %d signal(s)\n", iteration, stage, signals_);
    std::fflush(stderr);
    for (int i = 0; i < 6000 && g_signals < signals_; ++i) usleep(10000);
  }
  std::string stage_;
  int iteration_ = -1, signals_ = 1;
  bool done_ = false;
};

/// --place FILE: the placed views of FILE (a human run's summary.json, ChooserRecord::placed_views)
/// are chosen at their iterations, through the loop's ChoiceHook as `nbv human` chooses them; the
/// other iterations keep the engine's ranking.
void visitPlacedViews(exploration::Explorer& explorer, const std::string& file) {
  auto placed = std::make_shared<std::map<int, Isometry3>>();
  for (const exploration::PlacedView& v : io::readChooser(file).placed_views)
    if (!placed->emplace(v.iteration, exploration::poseOf(v, file)).second)
      throw InputError(file, "placed_views", "two views placed at iteration " + std::to_string(v.iteration));
  if (placed->empty()) throw InputError(file, "placed_views", "holds no placed view");
  explorer.setChoiceHook([placed](const exploration::ChoiceContext& c) {
    exploration::Choice choice;
    if (const auto it = placed->find(c.iteration); it != placed->end()) choice.placed = it->second;
    return choice;
  });
}

int runExplore(const ExploreOptions& o) {
  const bool tty = !o.quiet && isatty(fileno(stdout));
  if (o.quiet) spdlog::set_level(spdlog::level::err);
  const bool resuming = !o.resume.empty();

  // Bad input is reported before anything is written, except that a given --out still gets a
  // summary.json saying what was wrong (never the run being resumed: it keeps what it had, and
  // never a directory that is not this run's: io::claimNewRunDirectory).
  const std::string out_dir = resuming ? o.resume : o.out.empty() ? "runs/explore" : o.out;
  std::unique_ptr<simulation::SimulatedRun> run;
  bool setup_recorded = false;  // SimulatedRun's constructor records its own set-up failures
  StopSignals signals;
  try {
    TestHold hold;
    if (resuming && (!o.config.empty() || o.seed || !o.out.empty() || o.scene != scene::kDefaultScene || o.force))
      throw InputError("--resume", "", "continues the run with its own scene, config, seed and directory; "
                                       "drop --scene, --config, --seed, --out and --force");
    // Coverage judged for half a run is no figure: a resumed run keeps the oracle choice it began with.
    if (resuming && o.no_oracle)
      throw InputError("--resume", "--no-oracle", "continues the run with its own coverage oracle choice; drop --no-oracle");
    simulation::OracleOptions oracle;
    oracle.cache_dir = o.no_oracle_cache ? "" : o.cache_dir.empty() ? simulation::defaultCacheDir() : o.cache_dir;
    if (!o.quiet) oracle.log = [](const std::string& line) { std::printf("%s\n", line.c_str()); };
    oracle.stop_requested = [&hold] {
      hold.atOracle();
      return StopSignals::requested();
    };
    if (resuming) {
      if (o.print_config) {
        std::cout << simulation::toYaml(simulation::loadRunConfig(io::openForResume(o.resume).config_file));
        return kOk;
      }
      run = std::make_unique<simulation::SimulatedRun>(o.resume, oracle);
    } else {
      simulation::SimulatedRunOptions opts;
      opts.config = o.config.empty() ? simulation::parseRunConfig("", "defaults") : simulation::loadRunConfig(o.config);
      opts.config_file = o.config;
      if (o.seed) opts.config.exploration.seed = *o.seed;
      if (o.print_config) {
        std::cout << simulation::toYaml(opts.config);
        return kOk;
      }
      opts.scene = o.scene;
      opts.out_dir = out_dir;
      opts.force = o.force;
      opts.oracle = !o.no_oracle;
      opts.oracle_options = oracle;
      setup_recorded = true;
      run = std::make_unique<simulation::SimulatedRun>(opts);
    }

    ProgressPrinter progress(tty);
    std::vector<exploration::ExplorationObserver*> list{&hold};
    if (!o.quiet) list.push_back(&progress);
    exploration::ObserverList observers(list);
    exploration::RunSummary summary;
    signals.attach(run->explorer());
    if (!o.place.empty()) visitPlacedViews(run->explorer(), o.place);
    if (resuming && !o.quiet)
      std::printf("resumed %s after iteration %d\n", out_dir.c_str(), run->explorer().state().summary.iterations);
    summary = run->run(&observers);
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
    try {
      // An explicit --out that is this run's ends with a summary.json saying what went wrong.
      const std::string message = std::string("bad input: ") + e.what();
      if (run && !resuming) {
        run->writer().writeFailure(message);
      } else if (!resuming && !o.out.empty() && !setup_recorded) {
        const io::RunDirectoryLock lock = io::claimNewRunDirectory(out_dir, false);
        io::RunWriter(out_dir, io::RunMetadata{}, io::RunJudges{}).writeFailure(message);
      }
    } catch (const std::exception&) {
    }
    return kBadInput;
  } catch (const Interrupted& e) {
    // A signal during the set-up: a new run's summary.json says interrupted (SimulatedRun wrote
    // it); a resumed run keeps what it had.
    std::cerr << "interrupted: " << e.what() << (resuming ? "" : " (nothing to resume: run it again)") << "\n";
    return StopSignals::exitCode() ? StopSignals::exitCode() : kRunFailed;
  } catch (const IoError& e) {
    // The disk, not the input: summary.json says io_error when it can still be written, and the
    // last checkpoint is intact, so the run resumes once the cause is gone.
    std::cerr << "error: " << e.what() << "\n";
    if (run) {
      try {
        run->writer().writeIoError(e.what());
      } catch (const std::exception& again) {
        std::cerr << "error: summary.json could not record it either: " << again.what() << "\n";
      }
      std::cerr << "the run resumes from its last checkpoint once the cause is gone: nbv explore --resume " << out_dir
                << "\n";
    }
    return kRunFailed;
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
  cmd->add_option("--out", opts->out,
                  "output directory (default runs/explore): new or empty, else refused unless --force "
                  "(docs/RUN_OUTPUT.md, The run directory)");
  cmd->add_flag("--force", opts->force,
                "delete the run directory already in --out first (never a directory that is not a run's, "
                "never one a running nbv holds)");
  cmd->add_option("--resume", opts->resume,
                  "continue an interrupted run directory from its last completed iteration (its own scene, config and seed)");
  cmd->add_flag("--quiet", opts->quiet, "print nothing but errors");
  cmd->add_flag("--no-oracle", opts->no_oracle, "skip the coverage oracle (no observable_known_fraction)");
  cmd->add_flag("--no-oracle-cache", opts->no_oracle_cache, "compute the coverage oracle even when a cached one exists, and store nothing");
  cmd->add_option("--cache-dir", opts->cache_dir,
                  "where cached coverage oracles live (default $NBV_CACHE_DIR, else $XDG_CACHE_HOME/nbv-explorer, "
                  "else ~/.cache/nbv-explorer)");
  cmd->add_option("--place", opts->place,
                  "visit the views a person placed (a human run's summary.json, placed_views) at their iterations; "
                  "the others are the engine's (docs/HUMAN.md)");
  cmd->add_flag("--no-report", opts->no_report, "do not write report.html");
  cmd->add_flag("--print-config", opts->print_config, "print the effective configuration (YAML) and exit");
  cmd->callback([opts] {
    const int rc = runExplore(*opts);
    if (rc != kOk) throw CLI::RuntimeError(rc);
  });
}

}  // namespace nbv::cli

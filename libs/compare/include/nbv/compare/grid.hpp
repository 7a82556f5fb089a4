#pragma once
// The grid of `nbv compare`: scenes x strategies x seeds, one run directory each under
// DIR/runs/<scene>/<strategy>/seed_<n>/, the grid's file DIR/grid.json (what `--cell K` and
// `--collect` read back), the rule that decides whether a run on disk is finished, and a pool that
// runs each as a child process (`nbv explore`), N at a time.

#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace nbv::compare {

/// One run of the grid.
struct GridRun {
  std::string scene;     ///< label: the built-in name or the scene file's stem
  std::string strategy;  ///< Strategy::name
  std::uint64_t seed = 0;
  std::string dir;       ///< its run directory
  /// "<scene>/<strategy>/seed <n>": how errors and progress lines name the run.
  std::string label() const;
};

/// Every run, scenes outermost, then strategies, then seeds, under out_dir/runs/. A run's index
/// in this order is its cell number (`nbv compare --cell K`, a Slurm array task's id).
std::vector<GridRun> planGrid(const std::string& out_dir, const std::vector<std::string>& scenes,
                              const std::vector<std::string>& strategies, const std::vector<std::uint64_t>& seeds);

/// A scene of the grid.
struct GridScene {
  std::string label;  ///< the built-in name or the scene file's stem: DIR/runs/<label>
  std::string arg;    ///< what `nbv explore --scene` gets: the built-in name or the file's absolute path
};

/// What defines a grid besides the strategies' configs (DIR/configs/<strategy>.yaml): written to
/// DIR/grid.json by every `nbv compare` that plans a grid, read back by `--cell K` and `--collect`,
/// so a cell on another machine runs what the local run's cell K runs.
struct GridSpec {
  std::string title;  ///< of summary.md and compare.html
  std::vector<GridScene> scenes;
  std::vector<std::string> strategies;  ///< Strategy::name, in the tables' order
  std::vector<std::uint64_t> seeds;
  bool run_reports = false;  ///< each run also writes its report.html
};

/// planGrid over the spec's scene labels, strategies and seeds.
std::vector<GridRun> planGrid(const std::string& out_dir, const GridSpec& spec);

/// DIR/grid.json's name and text ({"format": "nbv-compare-grid/1", "title", "scenes": [{"label",
/// "scene"}], "strategies", "seeds", "run_reports"}).
std::string gridFile(const std::string& out_dir);
std::string gridSpecJson(const GridSpec& spec);

/// Reads a grid file. Throws InputError naming the file and the field when it is missing, not
/// JSON, of another format, or a field is absent or of the wrong type.
GridSpec readGridSpec(const std::string& file);

/// What a run directory holds.
enum class RunState {
  Missing,   ///< no summary.json
  Finished,  ///< summary.json says ok or failed, and config.yaml is the config this grid runs
  Stale,     ///< anything else: still "running" (a crash), interrupted, unreadable, another config
};

/// The state of `dir` for a run whose effective config (the text of its config.yaml) is
/// `expected_config_yaml`. A half-written run (killed, status "running") is Stale, never trusted.
RunState runState(const std::string& dir, const std::string& expected_config_yaml);

/// How a child process ended.
struct ChildResult {
  int code = -1;     ///< exit code, or 128 + the signal that killed it
  double cpu_s = 0;  ///< user + system CPU time: what the run costs on an idle machine's core
};

/// Runs argv[0] (a path) with its arguments as a child process, stdin from /dev/null, stdout and
/// stderr to log_file (truncated), and waits for it. Throws std::runtime_error when it cannot be
/// started.
ChildResult runChild(const std::vector<std::string>& argv, const std::string& log_file);

/// Progress of the pool, for the line printed after each finished task.
struct Progress {
  std::size_t done = 0, total = 0;
  double task_s = 0;     ///< wall time of the task that just finished
  double elapsed_s = 0;  ///< since the pool started
  double eta_s = 0;      ///< elapsed / done x (total - done): the pool's own pace so far
};

/// Calls task(i) for i in [0, n) on `jobs` threads (each task typically waits on one child
/// process, so a thread is a core), then done(i, progress) under a lock, in finishing order.
/// An exception from a task is passed to done through `error` (empty when none); the pool goes on.
void runPool(std::size_t n, int jobs, const std::function<void(std::size_t)>& task,
             const std::function<void(std::size_t, const Progress&, const std::string& error)>& done);

/// "1 h 02 min", "4 min 05 s", "12 s".
std::string formatDuration(double seconds);

}  // namespace nbv::compare

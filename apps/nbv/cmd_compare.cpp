// `nbv compare`: every strategy on the same scenes and seeds (issue 11). Each run (a cell of the
// grid) is a child `nbv explore` of this same binary, one per core: a run is then exactly what
// `nbv explore` writes (its run directory opens in the report), a crash stays inside its run, and
// no process-wide state (the explore command's signal handlers, log levels) is shared. The grid
// runs here (`--jobs N`) or as a Slurm job array (`--emit slurm`, each task `--cell K`), and
// `--collect` writes the tables of whatever has finished: all three go through the same grid file,
// cell runner and table writer. A Python
// strategy (`py:module:function`) is a child `python3 -m nbv explore --ranking` for the same
// reason as a child `nbv explore`: the CLI links no interpreter, and that command writes the run
// `nbv explore` would. The table of strategies, the grid, the resume rule, the job script
// and the tables live in nbv::compare; this wires them together.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <thread>

#include "commands.hpp"
#include "nbv/compare/grid.hpp"
#include "nbv/compare/results.hpp"
#include "nbv/compare/slurm.hpp"
#include "nbv/compare/strategies.hpp"
#include "nbv/core/atomic_file.hpp"
#include "nbv/core/data_path.hpp"
#include "nbv/core/error.hpp"
#include "nbv/report/compare_page.hpp"
#include "nbv/scene/scene.hpp"
#include "nbv/simulation/run_config.hpp"
#include "nbv/core/path_checks.hpp"

namespace nbv::cli {
namespace {

namespace fs = std::filesystem;

struct CompareOptions {
  std::string scenes;
  std::string strategies = "all";
  std::string seeds = "1-6";
  std::string config;
  int jobs = 0;
  std::string out;
  bool list = false;
  bool run_reports = false;
  std::string emit;               ///< "slurm": write the job array instead of running
  std::optional<long long> cell;  ///< run this one cell of the grid in --out
  std::string collect;            ///< the grid directory to collect
  std::vector<std::string> include_runs;  ///< run directories beside the grid (nbv human's runs)
  std::string protocol = "stop";
  double exclude_visited_m = 0.1;
};

/// One core per run: the engine's threaded stages run on one thread (results do not depend on it).
const std::vector<compare::Setting> kOneCore = {
    {"map.threads", "1"}, {"sampling.threads", "1"}, {"evaluation.threads", "1"}};

std::string readFile(const std::string& file, const std::string& what) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file, "", "cannot open (" + what + ")");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Each scene's label (the built-in name, or the file's stem) and what the child gets.
std::vector<compare::GridScene> resolveScenes(const std::string& list) {
  std::vector<compare::GridScene> out;
  for (const std::string& s : compare::splitList(list, "--scenes")) {
    scene::loadScene(s);  // bad scene files fail here, before any run, naming file and field
    const bool file = pathExists(s);
    compare::GridScene a{file ? fs::path(s).stem().string() : s, file ? fs::absolute(s).string() : s};
    for (const compare::GridScene& b : out)
      if (b.label == a.label)
        throw InputError("--scenes", "", "two scenes are both named '" + a.label + "' (" + b.arg + ", " + a.arg +
                                             "): their runs would share DIR/runs/" + a.label);
    out.push_back(a);
  }
  return out;
}

/// A strategy's effective run config: its file (or the base) with its keys and the one-core keys
/// set, read by the simulator's own loader, whose errors name the key and the value.
simulation::RunConfig strategyConfig(const compare::Strategy& s, const std::string& base_file,
                                     const std::vector<compare::Setting>& protocol) {
  const std::string file = s.config_file.empty() ? base_file : dataPath(s.config_file);
  std::vector<compare::Setting> settings = s.settings;
  settings.insert(settings.end(), kOneCore.begin(), kOneCore.end());
  settings.insert(settings.end(), protocol.begin(), protocol.end());
  std::string what = file;
  for (const auto& k : s.settings) what += " + " + k.key + ": " + k.value;
  try {
    return simulation::parseRunConfig(compare::applySettings(readFile(file, "config of strategy " + s.name), file, settings),
                                      what);
  } catch (const InputError& e) {
    throw InputError("strategy " + s.name + ": " + e.what());
  }
}

/// The log's last non-empty line: what a failed child said last.
std::string lastLine(const std::string& log) {
  std::ifstream in(log);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last;
}

/// The interpreter of Python strategies: $NBV_PYTHON, else Debian's own (docs/PYTHON.md).
std::string pythonExe() {
  const char* p = std::getenv("NBV_PYTHON");
  return p && *p ? p : "/usr/bin/python3";
}

/// A Python strategy's ranking must import before any run starts, as a bad config fails first.
void checkPythonRanking(const compare::Strategy& s, const fs::path& out_dir) {
  const std::string log = (out_dir / "configs" / (s.name + ".check.log")).string();
  const compare::ChildResult r = compare::runChild({pythonExe(), "-m", "nbv", "check-ranking", s.python_ranking}, log);
  if (r.code != 0)
    throw InputError("--strategies", "", "strategy " + s.name + ": " + lastLine(log) + " (" + pythonExe() +
                                             " -m nbv check-ranking " + s.python_ranking + "; PYTHONPATH must reach " +
                                             "the nbv package and the module)");
}

std::string selfExe() {
  char buf[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) throw std::runtime_error("cannot find the nbv binary (/proc/self/exe)");
  return std::string(buf, static_cast<std::size_t>(n));
}

std::string figures(const compare::RunResult& r) {
  std::ostringstream o;
  o << r.status;
  if (r.views) o << ", " << *r.views << " views";
  if (r.observable_known_fraction) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f", 100 * *r.observable_known_fraction);
    o << ", observable known " << buf << " %";
  }
  if (!r.stop_reason.empty()) o << ", " << r.stop_reason;
  return o.str();
}

/// A planned grid: what grid.json says, the runs, and each strategy's effective config.
struct Grid {
  compare::GridSpec spec;
  fs::path dir;
  std::vector<compare::GridRun> runs;
  std::map<std::string, simulation::RunConfig> configs;
  /// The Python strategies' rankings (`py:module:function`), by strategy name.
  std::map<std::string, std::string> python_ranking;
  /// Finished run directories outside the grid shown beside its strategies (--include-runs).
  std::vector<std::string> include_runs;

  fs::path configFile(const std::string& strategy) const { return dir / "configs" / (strategy + ".yaml"); }
  /// The config.yaml of a finished run of this grid (the resume rule's comparison).
  std::string expected(const compare::GridRun& r) const {
    simulation::RunConfig c = configs.at(r.strategy);
    c.exploration.seed = r.seed;
    return simulation::toYaml(c);
  }
  std::string sceneArg(const std::string& label) const {
    for (const auto& s : spec.scenes)
      if (s.label == label) return s.arg;
    throw std::logic_error("no scene " + label);
  }
  std::string shape() const {
    return std::to_string(spec.scenes.size()) + " scenes x " + std::to_string(spec.strategies.size()) +
           " strategies x " + std::to_string(spec.seeds.size()) + " seeds";
  }
  /// The cells that are not finished runs of this grid, in cell order.
  std::vector<std::size_t> unfinished() const {
    std::vector<std::size_t> todo;
    for (std::size_t i = 0; i < runs.size(); ++i)
      if (compare::runState(runs[i].dir, expected(runs[i])) != compare::RunState::Finished) todo.push_back(i);
    return todo;
  }
};

/// The grid of the command line: every strategy's config is read before any run starts (a bad one
/// fails the command alone); the configs and grid.json are written to DIR, so that `--cell K` and
/// `--collect DIR` see the same grid.
Grid planFromOptions(const CompareOptions& o) {
  if (o.scenes.empty()) throw InputError("--scenes", "", "required (built-in names or scene files, comma-separated)");
  if (o.out.empty()) throw InputError("--out", "", "required (the comparison's directory)");
  if (o.jobs < 0) throw InputError("--jobs", "", std::to_string(o.jobs) + " is negative (0 = one per core)");
  const auto strategies = compare::selectStrategies(o.strategies);
  Grid g;
  g.spec.seeds = compare::parseSeeds(o.seeds);
  g.spec.scenes = resolveScenes(o.scenes);
  g.spec.run_reports = o.run_reports;
  const std::string base_file = o.config.empty() ? dataPath("configs/default.yaml") : o.config;
  const auto protocol = compare::protocolSettings(o.protocol, o.exclude_visited_m);
  g.spec.title = "nbv compare: " + o.scenes + " (seeds " + o.seeds + ", protocol " + o.protocol + ")";
  // Every strategy's config is read before any run starts: a bad one fails the command alone.
  for (const auto& s : strategies) {
    g.configs[s.name] = strategyConfig(s, base_file, protocol);
    g.spec.strategies.push_back(s.name);
  }
  g.dir = fs::absolute(o.out);
  for (const auto& s : strategies)
    writeFileAtomically(g.configFile(s.name).string(), simulation::toYaml(g.configs[s.name]));
  for (const auto& s : strategies)
    if (!s.python_ranking.empty()) {
      checkPythonRanking(s, g.dir);
      g.python_ranking[s.name] = s.python_ranking;
    }
  writeFileAtomically(compare::gridFile(g.dir.string()), compare::gridSpecJson(g.spec));
  g.runs = compare::planGrid(g.dir.string(), g.spec);
  return g;
}

/// The grid a `nbv compare --out DIR` wrote: grid.json and configs/<strategy>.yaml, read by the
/// simulator's loader as the runs read them.
Grid readGrid(const std::string& dir) {
  Grid g;
  g.dir = fs::absolute(dir);
  g.spec = compare::readGridSpec(compare::gridFile(g.dir.string()));
  for (const auto& name : g.spec.strategies) {
    const std::string file = g.configFile(name).string();
    g.configs[name] = simulation::parseRunConfig(readFile(file, "config of strategy " + name), file);
    for (const auto& s : compare::selectStrategies(name))  // a Python strategy's name says its ranking
      if (!s.python_ranking.empty()) g.python_ranking[name] = s.python_ranking;
  }
  g.runs = compare::planGrid(g.dir.string(), g.spec);
  return g;
}

/// Runs cell k as a child `nbv explore`, whatever its directory held before: a half-written run is
/// redone from its start. Throws std::runtime_error when the child leaves no finished run.
compare::ChildResult runCell(const Grid& g, std::size_t k, const std::string& exe) {
  const compare::GridRun& r = g.runs.at(k);
  fs::remove_all(r.dir);
  fs::create_directories(fs::path(r.dir).parent_path());
  const std::string log = r.dir + ".log";
  std::vector<std::string> argv = {"explore",  "--scene", g.sceneArg(r.scene),
                                   "--config", g.configFile(r.strategy).string(),
                                   "--seed",   std::to_string(r.seed), "--out", r.dir, "--quiet"};
  const auto py = g.python_ranking.find(r.strategy);
  if (py != g.python_ranking.end()) {
    // python3 -m nbv explore writes no report (`nbv report DIR` does).
    argv.insert(argv.begin(), {pythonExe(), "-m", "nbv"});
    argv.insert(argv.end(), {"--ranking", py->second});
  } else {
    argv.insert(argv.begin(), exe);
    if (!g.spec.run_reports) argv.push_back("--no-report");
  }
  const compare::ChildResult child = compare::runChild(argv, log);
  if (compare::runState(r.dir, g.expected(r)) != compare::RunState::Finished)
    throw std::runtime_error("exit code " + std::to_string(child.code) + ", no finished run (" + lastLine(log) +
                             "; log " + log + ")");
  return child;
}

/// A cell without a finished run of this grid, and why.
struct MissingCell {
  std::size_t cell;
  std::string why;
};

/// results.csv, summary.md and compare.html from the finished cells; the others are rows with
/// status "error" (left out of the tables) and are returned.
std::vector<MissingCell> writeTables(const Grid& g) {
  std::vector<compare::RunResult> results;
  std::vector<MissingCell> missing;
  for (std::size_t k = 0; k < g.runs.size(); ++k) {
    const compare::GridRun& r = g.runs[k];
    const compare::RunState state = compare::runState(r.dir, g.expected(r));
    if (state == compare::RunState::Finished) {
      results.push_back(compare::readRunResult(r.dir, r.scene, r.strategy, r.seed));
      continue;
    }
    compare::RunResult e;
    e.scene = r.scene;
    e.strategy = r.strategy;
    e.seed = r.seed;
    e.status = "error";
    e.error = state == compare::RunState::Missing
                  ? "no summary.json: not run yet"
                  : "not a finished run of this grid: still running, killed, interrupted or another config";
    results.push_back(e);
    missing.push_back({k, e.error});
  }
  std::vector<std::string> scene_labels;
  for (const auto& s : g.spec.scenes) scene_labels.push_back(s.label);
  // Runs from outside the grid (a person's, nbv human) as strategies of their own, on the grid's
  // scene they explored: matched by the scene's label, argument or file.
  std::vector<std::string> strategies = g.spec.strategies;
  for (const std::string& dir : g.include_runs) {
    compare::RunResult r = compare::readIncludedRun(dir);
    const nlohmann::json s = nlohmann::json::parse(std::ifstream(fs::path(dir) / "summary.json"));
    const std::string file = s.value("scene_file", std::string());
    std::error_code ec;
    const auto same = [&](const compare::GridScene& sc) {
      return sc.label == r.scene || sc.arg == r.scene || (!file.empty() && fs::equivalent(sc.arg, file, ec));
    };
    const auto sc = std::find_if(g.spec.scenes.begin(), g.spec.scenes.end(), same);
    if (sc == g.spec.scenes.end())
      throw InputError(dir + "/summary.json", "scene", "'" + r.scene + "' is none of the grid's scenes (--scenes)");
    r.scene = sc->label;
    if (std::find(strategies.begin(), strategies.end(), r.strategy) == strategies.end()) strategies.push_back(r.strategy);
    results.push_back(std::move(r));
  }
  writeFileAtomically((g.dir / "results.csv").string(), compare::resultsCsv(results));
  writeFileAtomically((g.dir / "summary.md").string(),
                      compare::summaryMarkdown(results, scene_labels, strategies, g.spec.title));
  report::writeComparePage(compare::comparePageData(results, scene_labels, strategies, g.spec.title).dump(),
                           (g.dir / "compare.html").string());
  std::printf("wrote %s/results.csv, summary.md, compare.html\n", g.dir.c_str());
  return missing;
}

/// The local grid: every unfinished cell, `jobs` at a time, then the tables.
int runLocal(const Grid& g, int jobs_option) {
  const std::vector<std::size_t> todo = g.unfinished();
  const int jobs = jobs_option > 0 ? jobs_option : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  std::printf("nbv compare: %zu runs (%s), %zu finished before, %zu to run, %d at a time, into %s\n", g.runs.size(),
              g.shape().c_str(), g.runs.size() - todo.size(), todo.size(), jobs, g.dir.c_str());
  std::fflush(stdout);

  const std::string exe = selfExe();
  std::vector<std::string> errors;
  std::vector<double> cpu_s(todo.size(), 0.0);
  double cpu_total = 0;
  compare::runPool(
      todo.size(), jobs, [&](std::size_t k) { cpu_s[k] = runCell(g, todo[k], exe).cpu_s; },
      [&](std::size_t k, const compare::Progress& p, const std::string& error) {
        const compare::GridRun& r = g.runs[todo[k]];
        std::string what = error.empty() ? figures(compare::readRunResult(r.dir, r.scene, r.strategy, r.seed))
                                         : "ERROR: " + error;
        if (!error.empty()) errors.push_back(r.label() + ": " + error);
        cpu_total += cpu_s[k];
        std::printf("[%zu/%zu] %s: %s (%s, cpu %s); ETA %s\n", p.done, p.total, r.label().c_str(), what.c_str(),
                    compare::formatDuration(p.task_s).c_str(), compare::formatDuration(cpu_s[k]).c_str(),
                    p.done == p.total ? "done" : compare::formatDuration(p.eta_s).c_str());
        std::fflush(stdout);
      });

  if (!todo.empty())
    std::printf("ran %zu runs: cpu %s in all, %s per run\n", todo.size(), compare::formatDuration(cpu_total).c_str(),
                compare::formatDuration(cpu_total / static_cast<double>(todo.size())).c_str());
  writeTables(g);
  if (!errors.empty()) {
    std::fprintf(stderr, "error: %zu run(s) without a result:\n", errors.size());
    for (const auto& e : errors) std::fprintf(stderr, "  %s\n", e.c_str());
    return kRunFailed;
  }
  return kOk;
}

/// `--cell K`: cell K of the grid in DIR, unless it is a finished run of it (the resume rule).
int runOneCell(const Grid& g, long long k) {
  if (k < 0 || static_cast<std::size_t>(k) >= g.runs.size())
    throw InputError("--cell", "", std::to_string(k) + " is not a cell of " + compare::gridFile(g.dir.string()) +
                                       " (0 to " + std::to_string(static_cast<long long>(g.runs.size()) - 1) + ")");
  const std::size_t cell = static_cast<std::size_t>(k);
  const compare::GridRun& r = g.runs[cell];
  const std::string name = "cell " + std::to_string(cell) + " of " + std::to_string(g.runs.size()) + ", " + r.label();
  if (compare::runState(r.dir, g.expected(r)) == compare::RunState::Finished) {
    std::printf("%s: finished before, kept (%s)\n", name.c_str(), r.dir.c_str());
    return kOk;
  }
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  try {
    const compare::ChildResult child = runCell(g, cell, selfExe());
    std::printf("%s: %s (%s, cpu %s)\n", name.c_str(),
                figures(compare::readRunResult(r.dir, r.scene, r.strategy, r.seed)).c_str(),
                compare::formatDuration(std::chrono::duration<double>(Clock::now() - t0).count()).c_str(),
                compare::formatDuration(child.cpu_s).c_str());
  } catch (const std::runtime_error& e) {
    std::fprintf(stderr, "error: %s: %s\n", name.c_str(), e.what());
    return kRunFailed;
  }
  return kOk;
}

/// `--collect DIR`: the tables of whatever cells have finished, and the list of the others.
int collect(const Grid& g) {
  const std::vector<MissingCell> missing = writeTables(g);
  std::printf("nbv compare --collect: %zu cells (%s), %zu finished, %zu missing\n", g.runs.size(), g.shape().c_str(),
              g.runs.size() - missing.size(), missing.size());
  if (missing.empty()) return kOk;
  std::vector<std::size_t> cells;
  for (const auto& m : missing) {
    std::fprintf(stderr, "missing: cell %zu, %s: %s\n", m.cell, g.runs[m.cell].label().c_str(), m.why.c_str());
    cells.push_back(m.cell);
  }
  std::fprintf(stderr, "to run them: sbatch --array=%s %s (or nbv compare --cell K --out %s)\n",
               compare::arraySpec(cells).c_str(), compare::slurmScriptFile(g.dir.string()).c_str(), g.dir.c_str());
  return kRunFailed;
}

/// `--emit slurm`: the job array over the unfinished cells, nothing run here.
int emitSlurm(const Grid& g, int max_running) {
  const std::vector<std::size_t> todo = g.unfinished();
  const std::string script = compare::slurmScriptFile(g.dir.string());
  std::printf("nbv compare: %zu cells (%s), %zu finished before, %zu in the job array\n", g.runs.size(),
              g.shape().c_str(), g.runs.size() - todo.size(), todo.size());
  if (todo.empty()) {
    fs::remove(script);  // an old array over finished cells would only redo nothing
    std::printf("every cell is finished: nbv compare --collect %s\n", g.dir.c_str());
    return kOk;
  }
  compare::SlurmJob job{selfExe(), g.dir.string(), todo, max_running, {{"NBV_DATA_DIR", dataDir()}}};
  // The cache is pinned only when set: otherwise each node's default (the user's home) is used.
  if (const char* cache = std::getenv("NBV_CACHE_DIR"); cache && *cache) job.environment.emplace_back("NBV_CACHE_DIR", cache);
  const std::string text = compare::slurmScript(job);
  fs::create_directories(fs::path(script).parent_path());  // sbatch needs the output's directory to exist
  writeFileAtomically(script, text);
  std::printf("wrote %s\nsubmit: sbatch %s\nthen:   nbv compare --collect %s\n", script.c_str(), script.c_str(),
              g.dir.c_str());
  return kOk;
}

int runCompare(const CompareOptions& o) {
  if (o.list) {
    for (const auto& s : compare::strategies()) std::cout << s.name << "\n";
    return kOk;
  }
  if (!o.collect.empty()) {
    Grid g = readGrid(o.collect);
    g.include_runs = o.include_runs;
    return collect(g);
  }
  if (o.cell) {
    if (o.out.empty()) throw InputError("--out", "", "required with --cell (the grid's directory)");
    return runOneCell(readGrid(o.out), *o.cell);
  }
  Grid g = planFromOptions(o);
  g.include_runs = o.include_runs;
  if (o.emit == "slurm") return emitSlurm(g, o.jobs);
  return runLocal(g, o.jobs);
}

}  // namespace

void registerCompare(CLI::App& app) {
  auto o = std::make_shared<CompareOptions>();
  auto* cmd = app.add_subcommand("compare", "run strategies side by side on the same scenes and seeds, write "
                                            "results.csv, summary.md and compare.html");
  cmd->add_option("--scenes", o->scenes, "built-in scene names or scene files, comma-separated");
  cmd->add_option("--strategies", o->strategies, "strategy names, comma-separated, or all (--list-strategies); "
                 "py:package.module:function[@STRATEGY] runs a Python ranking (docs/PYTHON.md)")
      ->capture_default_str();
  cmd->add_option("--seeds", o->seeds, "seeds: N, A-B, or a comma list of those")->capture_default_str();
  cmd->add_option("--include-runs", o->include_runs,
                  "finished run directories shown beside the strategies on their scene, as the strategy of their "
                  "summary's explorer and condition (nbv human's runs: human:blind, human:assisted)");
  cmd->add_option("--config", o->config, "base run config the strategies are overlays of (default configs/default.yaml)");
  cmd->add_option("--jobs", o->jobs, "runs at a time (default: one per core)");
  cmd->add_option("--out", o->out, "output directory: runs/, configs/, results.csv, summary.md, compare.html");
  cmd->add_option("--protocol", o->protocol,
                  "stop (each strategy's own ending: Eq. 2's threshold, the stall rule) or budget:N (N views, no "
                  "threshold or stall rule, views near a visited one excluded: the reference harness's)")
      ->capture_default_str();
  cmd->add_option("--exclude-visited-m", o->exclude_visited_m,
                  "budget:N: candidates whose camera is within this distance of a visited view's are dropped")
      ->capture_default_str();
  cmd->add_flag("--list-strategies", o->list, "print the strategies' names, one per line, and exit");
  cmd->add_flag("--run-reports", o->run_reports, "also write each run's report.html (slower)");
  cmd->add_option("--emit", o->emit, "write a job script over the grid's unfinished cells instead of running them: "
                                     "slurm (DIR/slurm/compare.sbatch, docs/COMPARE.md)")
      ->check(CLI::IsMember({"slurm"}));
  auto* cell = cmd->add_option("--cell", o->cell, "run cell K of the grid in --out (what a Slurm array task runs)");
  auto* collect = cmd->add_option("--collect", o->collect,
                                  "write results.csv, summary.md and compare.html of the grid in DIR from its "
                                  "finished cells and list the missing ones (exit code 1 while any is missing)");
  // A cell and a collection read the grid from its directory: the options that define one are refused.
  for (CLI::Option* from_dir : {cell, collect})
    for (const char* defining : {"--scenes", "--strategies", "--seeds", "--config", "--jobs", "--run-reports", "--emit",
                                 "--protocol", "--exclude-visited-m"})
      from_dir->excludes(defining);
  cell->excludes(collect);
  collect->excludes("--out");
  cmd->callback([o] {
    const int rc = runCompare(*o);
    if (rc != kOk) throw CLI::RuntimeError(rc);
  });
}

}  // namespace nbv::cli

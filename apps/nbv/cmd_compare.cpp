// `nbv compare`: every strategy on the same scenes and seeds (issue 11). Each run is a child
// `nbv explore` of this same binary, one per core: a run is then exactly what `nbv explore`
// writes (its run directory opens in the report), a crash stays inside its run, and no
// process-wide state (the explore command's signal handlers, log levels) is shared. A Python
// strategy (`py:module:function`) is a child `python3 -m nbv explore --ranking` for the same
// reason: the CLI links no interpreter, and that command writes the run `nbv explore` would. The table of
// strategies, the resume rule and the tables live in nbv::compare; this wires them together.
#include <unistd.h>

#include <climits>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <thread>

#include "commands.hpp"
#include "nbv/compare/grid.hpp"
#include "nbv/compare/results.hpp"
#include "nbv/compare/strategies.hpp"
#include "nbv/core/atomic_file.hpp"
#include "nbv/core/data_path.hpp"
#include "nbv/core/error.hpp"
#include "nbv/report/compare_page.hpp"
#include "nbv/scene/scene.hpp"
#include "nbv/simulation/run_config.hpp"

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

/// A scene argument: its label (the built-in name, or the file's stem) and what the child gets.
struct SceneArg {
  std::string label, arg;
};

std::vector<SceneArg> resolveScenes(const std::string& list) {
  std::vector<SceneArg> out;
  for (const std::string& s : compare::splitList(list, "--scenes")) {
    scene::loadScene(s);  // bad scene files fail here, before any run, naming file and field
    const bool file = fs::exists(s);
    SceneArg a{file ? fs::path(s).stem().string() : s, file ? fs::absolute(s).string() : s};
    for (const SceneArg& b : out)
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

int runCompare(const CompareOptions& o) {
  if (o.list) {
    for (const auto& s : compare::strategies()) std::cout << s.name << "\n";
    return kOk;
  }
  if (o.scenes.empty()) throw InputError("--scenes", "", "required (built-in names or scene files, comma-separated)");
  if (o.out.empty()) throw InputError("--out", "", "required (the comparison's directory)");
  if (o.jobs < 0) throw InputError("--jobs", "", std::to_string(o.jobs) + " is negative (0 = one per core)");
  const auto strategies = compare::selectStrategies(o.strategies);
  const auto seeds = compare::parseSeeds(o.seeds);
  const auto scenes = resolveScenes(o.scenes);
  const std::string base_file = o.config.empty() ? dataPath("configs/default.yaml") : o.config;
  const auto protocol = compare::protocolSettings(o.protocol, o.exclude_visited_m);

  // Every strategy's config is read before any run starts: a bad one fails the command alone.
  std::map<std::string, simulation::RunConfig> configs;
  for (const auto& s : strategies) configs[s.name] = strategyConfig(s, base_file, protocol);
  const fs::path out_dir = fs::absolute(o.out);
  for (const auto& s : strategies)
    writeFileAtomically((out_dir / "configs" / (s.name + ".yaml")).string(), simulation::toYaml(configs[s.name]));
  std::map<std::string, std::string> python_ranking;
  for (const auto& s : strategies)
    if (!s.python_ranking.empty()) {
      checkPythonRanking(s, out_dir);
      python_ranking[s.name] = s.python_ranking;
    }

  std::vector<std::string> scene_labels, strategy_names;
  for (const auto& s : scenes) scene_labels.push_back(s.label);
  for (const auto& s : strategies) strategy_names.push_back(s.name);
  const auto grid = compare::planGrid(out_dir.string(), scene_labels, strategy_names, seeds);
  const auto expected = [&](const compare::GridRun& r) {
    simulation::RunConfig c = configs.at(r.strategy);
    c.exploration.seed = r.seed;
    return simulation::toYaml(c);
  };
  const auto sceneArg = [&](const std::string& label) {
    for (const auto& s : scenes)
      if (s.label == label) return s.arg;
    throw std::logic_error("no scene " + label);
  };

  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < grid.size(); ++i)
    if (compare::runState(grid[i].dir, expected(grid[i])) != compare::RunState::Finished) todo.push_back(i);
  const int jobs = o.jobs > 0 ? o.jobs : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  std::printf("nbv compare: %zu runs (%zu scenes x %zu strategies x %zu seeds), %zu finished before, %zu to run, "
              "%d at a time, into %s\n",
              grid.size(), scenes.size(), strategies.size(), seeds.size(), grid.size() - todo.size(), todo.size(), jobs,
              out_dir.c_str());
  std::fflush(stdout);

  const std::string exe = selfExe();
  std::vector<std::string> errors;
  std::vector<double> cpu_s(todo.size(), 0.0);
  double cpu_total = 0;
  compare::runPool(
      todo.size(), jobs,
      [&](std::size_t k) {
        const compare::GridRun& r = grid[todo[k]];
        // Whatever was there is not trusted: a half-written run is redone from its start.
        fs::remove_all(r.dir);
        fs::create_directories(fs::path(r.dir).parent_path());
        const std::string log = r.dir + ".log";
        const auto py = python_ranking.find(r.strategy);
        std::vector<std::string> argv = {"explore", "--scene", sceneArg(r.scene),
                                         "--config", (out_dir / "configs" / (r.strategy + ".yaml")).string(),
                                         "--seed",   std::to_string(r.seed), "--out", r.dir, "--quiet"};
        if (py != python_ranking.end()) {
          // python3 -m nbv explore writes no report (`nbv report DIR` does).
          argv.insert(argv.begin(), {pythonExe(), "-m", "nbv"});
          argv.insert(argv.end(), {"--ranking", py->second});
        } else {
          argv.insert(argv.begin(), exe);
          if (!o.run_reports) argv.push_back("--no-report");
        }
        const compare::ChildResult child = compare::runChild(argv, log);
        cpu_s[k] = child.cpu_s;
        if (compare::runState(r.dir, expected(r)) != compare::RunState::Finished)
          throw std::runtime_error("exit code " + std::to_string(child.code) + ", no finished run (" + lastLine(log) +
                                   "; log " + log + ")");
      },
      [&](std::size_t k, const compare::Progress& p, const std::string& error) {
        const compare::GridRun& r = grid[todo[k]];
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
  std::vector<compare::RunResult> results;
  for (const auto& r : grid) results.push_back(compare::readRunResult(r.dir, r.scene, r.strategy, r.seed));
  const std::string title = "nbv compare: " + o.scenes + " (seeds " + o.seeds + ", protocol " + o.protocol + ")";
  writeFileAtomically((out_dir / "results.csv").string(), compare::resultsCsv(results));
  writeFileAtomically((out_dir / "summary.md").string(),
                         compare::summaryMarkdown(results, scene_labels, strategy_names, title));
  report::writeComparePage(compare::comparePageData(results, scene_labels, strategy_names, title).dump(),
                           (out_dir / "compare.html").string());
  std::printf("wrote %s/results.csv, summary.md, compare.html\n", out_dir.c_str());
  if (!errors.empty()) {
    std::fprintf(stderr, "error: %zu run(s) without a result:\n", errors.size());
    for (const auto& e : errors) std::fprintf(stderr, "  %s\n", e.c_str());
    return kRunFailed;
  }
  return kOk;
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
  cmd->callback([o] {
    const int rc = runCompare(*o);
    if (rc != kOk) throw CLI::RuntimeError(rc);
  });
}

}  // namespace nbv::cli

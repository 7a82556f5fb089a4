#include "nbv/compare/grid.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/time.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "nbv/core/error.hpp"
#include "nbv/core/path_checks.hpp"

extern char** environ;

namespace nbv::compare {

namespace fs = std::filesystem;
using nlohmann::json;

std::string GridRun::label() const { return scene + "/" + strategy + "/seed " + std::to_string(seed); }

std::vector<GridRun> planGrid(const std::string& out_dir, const std::vector<std::string>& scenes,
                              const std::vector<std::string>& strategies, const std::vector<std::uint64_t>& seeds) {
  std::vector<GridRun> runs;
  for (const auto& scene : scenes)
    for (const auto& strategy : strategies)
      for (const std::uint64_t seed : seeds)
        runs.push_back({scene, strategy, seed,
                        (fs::path(out_dir) / "runs" / scene / strategy / ("seed_" + std::to_string(seed))).string()});
  return runs;
}

std::vector<GridRun> planGrid(const std::string& out_dir, const GridSpec& spec) {
  std::vector<std::string> labels;
  for (const auto& s : spec.scenes) labels.push_back(s.label);
  return planGrid(out_dir, labels, spec.strategies, spec.seeds);
}

namespace {

constexpr const char* kGridFormat = "nbv-compare-grid/1";

}  // namespace

std::string gridFile(const std::string& out_dir) { return (fs::path(out_dir) / "grid.json").string(); }

std::string gridSpecJson(const GridSpec& spec) {
  json scenes = json::array();
  for (const auto& s : spec.scenes) scenes.push_back({{"label", s.label}, {"scene", s.arg}});
  const json j = {{"format", kGridFormat}, {"title", spec.title},           {"scenes", scenes},
                  {"strategies", spec.strategies}, {"seeds", spec.seeds}, {"run_reports", spec.run_reports}};
  return j.dump(2) + "\n";
}

GridSpec readGridSpec(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file, "", "cannot open (the grid's file, written by nbv compare --out DIR)");
  json j;
  try {
    j = json::parse(in);
  } catch (const std::exception& e) {
    throw InputError(file, "", std::string("not valid JSON: ") + e.what());
  }
  // Each value by its path in the file, so an edited or truncated grid file names what is wrong.
  using Is = bool (json::*)() const noexcept;
  const auto typed = [&](const json& v, const std::string& path, Is is, const char* type) -> const json& {
    if (!(v.*is)()) throw InputError(file, path, std::string("must be ") + type + ", got " + v.dump());
    return v;
  };
  const auto member = [&](const json& parent, const std::string& key, const std::string& path, Is is,
                          const char* type) -> const json& {
    if (!parent.is_object() || !parent.contains(key)) throw InputError(file, path, "missing");
    return typed(parent.at(key), path, is, type);
  };
  const auto item = [](const std::string& list, std::size_t i) { return list + "[" + std::to_string(i) + "]"; };
  // Labels and strategy names become directory and file names under DIR.
  const auto directoryName = [&](const std::string& name, const std::string& path) {
    if (name.empty() || name == "." || name == ".." || name.find('/') != std::string::npos)
      throw InputError(file, path, "'" + name + "' cannot name a directory or file under the grid's directory");
    return name;
  };

  const auto format = member(j, "format", "format", &json::is_string, "a string").get<std::string>();
  if (format != kGridFormat)
    throw InputError(file, "format", "'" + format + "' is not " + kGridFormat + " (another version of nbv wrote it)");
  GridSpec spec;
  spec.title = member(j, "title", "title", &json::is_string, "a string").get<std::string>();
  spec.run_reports = member(j, "run_reports", "run_reports", &json::is_boolean, "true or false").get<bool>();
  const json& scenes = member(j, "scenes", "scenes", &json::is_array, "a list");
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    const std::string path = item("scenes", i);
    const auto label = member(scenes[i], "label", path + ".label", &json::is_string, "a string").get<std::string>();
    spec.scenes.push_back({directoryName(label, path + ".label"),
                           member(scenes[i], "scene", path + ".scene", &json::is_string, "a string").get<std::string>()});
  }
  const json& strategies = member(j, "strategies", "strategies", &json::is_array, "a list");
  for (std::size_t i = 0; i < strategies.size(); ++i) {
    const std::string path = item("strategies", i);
    spec.strategies.push_back(directoryName(typed(strategies[i], path, &json::is_string, "a string").get<std::string>(), path));
  }
  const json& seeds = member(j, "seeds", "seeds", &json::is_array, "a list");
  for (std::size_t i = 0; i < seeds.size(); ++i)
    spec.seeds.push_back(
        typed(seeds[i], item("seeds", i), &json::is_number_unsigned, "a seed (an integer >= 0)").get<std::uint64_t>());
  return spec;
}

namespace {

std::string readText(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

RunState runState(const std::string& dir, const std::string& expected_config_yaml) {
  const fs::path summary_file = fs::path(dir) / "summary.json";
  if (!pathExists(summary_file)) return RunState::Missing;
  nlohmann::json summary;
  try {
    std::ifstream in(summary_file);
    summary = nlohmann::json::parse(in);
  } catch (const std::exception&) {
    return RunState::Stale;
  }
  // The writer says "running" until onFinish/writeFailure: a run killed part way still says so.
  // "interrupted" runs could be resumed by `nbv explore --resume`, but the grid redoes them:
  // a whole run from its start is the one rule that cannot depend on where it stopped.
  const std::string status = summary.value("status", "");
  if (status != "ok" && status != "failed") return RunState::Stale;
  if (readText(fs::path(dir) / "config.yaml") != expected_config_yaml) return RunState::Stale;
  return RunState::Finished;
}

ChildResult runChild(const std::vector<std::string>& argv, const std::string& log_file) {
  if (argv.empty()) throw std::logic_error("runChild: no program");
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw std::runtime_error("cannot start " + argv[0] + ": " + std::strerror(rc));
  int status = 0;
  struct rusage usage {};
  while (wait4(pid, &status, 0, &usage) < 0) {
    if (errno != EINTR) throw std::runtime_error("wait4 failed: " + std::string(std::strerror(errno)));
  }
  ChildResult r;
  if (WIFEXITED(status)) r.code = WEXITSTATUS(status);
  else if (WIFSIGNALED(status)) r.code = 128 + WTERMSIG(status);
  const auto seconds = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); };
  r.cpu_s = seconds(usage.ru_utime) + seconds(usage.ru_stime);
  return r;
}

void runPool(std::size_t n, int jobs, const std::function<void(std::size_t)>& task,
             const std::function<void(std::size_t, const Progress&, const std::string&)>& done) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  std::atomic<std::size_t> next{0};
  std::mutex mutex;
  std::size_t finished = 0;
  const auto worker = [&] {
    for (std::size_t i = next++; i < n; i = next++) {
      const auto t0 = Clock::now();
      std::string error;
      try {
        task(i);
      } catch (const std::exception& e) {
        error = e.what();
        if (error.empty()) error = "unknown error";
      }
      const auto t1 = Clock::now();
      std::lock_guard<std::mutex> lock(mutex);
      Progress p;
      p.done = ++finished;
      p.total = n;
      p.task_s = std::chrono::duration<double>(t1 - t0).count();
      p.elapsed_s = std::chrono::duration<double>(t1 - start).count();
      p.eta_s = p.elapsed_s / static_cast<double>(p.done) * static_cast<double>(n - p.done);
      done(i, p, error);
    }
  };
  const int threads = std::max(1, std::min<int>(jobs, static_cast<int>(std::max<std::size_t>(n, 1))));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
}

std::string formatDuration(double seconds) {
  const long s = std::lround(std::max(0.0, seconds));
  char buf[64];
  if (s >= 3600) std::snprintf(buf, sizeof buf, "%ld h %02ld min", s / 3600, (s % 3600) / 60);
  else if (s >= 60) std::snprintf(buf, sizeof buf, "%ld min %02ld s", s / 60, s % 60);
  else std::snprintf(buf, sizeof buf, "%ld s", s);
  return buf;
}

}  // namespace nbv::compare

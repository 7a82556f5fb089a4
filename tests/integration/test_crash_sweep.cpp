// Crash at any point (issue 24): a short run is killed (SIGKILL, through the LD_PRELOAD shim
// fault_shim.cpp) just before its k-th file write or rename, for every k the run makes. After each
// kill every file in the run directory parses, and `nbv explore --resume` finishes the run into
// exactly the uninterrupted one (final.bt and poses.csv byte for byte); a run killed before its
// first checkpoint is refused by --resume with exit 2, never resumed into something else. The same
// shim makes the k-th write fail instead (ENOSPC from then on, or EIO once): the run ends with
// io_error and exit 1, leaves no temporary, and resumes into the same run once the disk is fine.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "nbv/map/occupancy_map.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const std::string kSrc = NBV_SOURCE_DIR;
const std::string kNbv = NBV_BINARY;
const std::string kShim = NBV_FAULT_SHIM;

fs::path workDir() {
  static const fs::path d = [] {
    const fs::path p = fs::temp_directory_path() / ("nbv_crash_" + std::to_string(::getpid()));
    fs::remove_all(p);
    fs::create_directories(p);
    return p;
  }();
  return d;
}

// Two iterations of few candidates on a small image, the early stops off: about 0.1 s of CPU a
// run, and every run makes the same writes.
fs::path configFile() {
  const fs::path p = workDir() / "config.yaml";
  if (!fs::exists(p))
    std::ofstream(p) << "seed: 7\ncamera:\n  width: 160\n  height: 120\nsampling:\n  n_candidates: 6\n"
                        "stop:\n  max_iterations: 2\n  score_threshold: 0.0\n  stall_iterations: 0\n"
                        "sensing:\n  sense_while_moving: false\noracle:\n  n_poses: 10\n";
  return p;
}

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Runs nbv with `args` and the environment additions `env` (NAME=value), output to `log`;
// returns the exit code, or 128 + signal.
int run(const std::vector<std::string>& args, const std::vector<std::string>& env, const fs::path& log) {
  const pid_t pid = fork();
  if (pid == 0) {
    for (const auto& e : env) putenv(const_cast<char*>(e.c_str()));
    std::vector<char*> argv{const_cast<char*>(kNbv.c_str())};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    execv(argv[0], argv.data());
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

std::vector<std::string> exploreArgs(const fs::path& out) {
  return {"explore", "--scene", kSrc + "/tests/data/scene_small.yaml", "--config", configFile().string(),
          "--seed", "5", "--quiet", "--no-report", "--out", out.string()};
}

std::vector<std::string> env(const std::vector<std::string>& extra) {
  std::vector<std::string> e = {"LD_PRELOAD=" + kShim, "NBV_CACHE_DIR=" + (workDir() / "cache").string()};
  e.insert(e.end(), extra.begin(), extra.end());
  return e;
}

// Every complete file of the run directory parses; a temporary (*.tmp.*) is the one thing a kill
// may leave half written. Returns what failed to parse, empty when all did.
std::string unparsable(const fs::path& dir) {
  std::string bad;
  nbv::map::MapConfig mc;  // the test config's resolution (the default)
  const nbv::Aabb volume{nbv::Vec3(0.7, -0.4, 0.4), nbv::Vec3(1.3, 0.4, 0.9)};  // tests/data/scene_small.yaml
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const fs::path& p = e.path();
    const std::string name = p.filename().string(), ext = p.extension().string();
    if (name.find(".tmp") != std::string::npos) continue;
    try {
      if (ext == ".json") {
        const json parsed = json::parse(readFile(p));
        if (parsed.is_discarded()) throw std::runtime_error("discarded");
      } else if (ext == ".yaml") {
        const YAML::Node parsed = YAML::LoadFile(p.string());
        if (!parsed) throw std::runtime_error("empty YAML");
      } else if (ext == ".bt" || ext == ".ot") {
        if (nbv::map::loadOccupancyMap(p.string(), mc, volume)->explorationGrid().count() == 0)
          throw std::runtime_error("an empty map");
      } else if (ext == ".nbvc") {
        // A checkpoint chain file (docs/RUN_OUTPUT.md): its magic, and its FNV-1a 64 trailer over
        // every byte before it, so a torn write shows.
        const std::string b = readFile(p);
        if (b.size() < 16 || b.compare(0, 8, "NBVCKPT\n") != 0) throw std::runtime_error("no NBVCKPT header");
        std::uint64_t h = 1469598103934665603ull, sum = 0;
        for (std::size_t i = 0; i < b.size() - 8; ++i)
          h = (h ^ static_cast<unsigned char>(b[i])) * 1099511628211ull;
        std::memcpy(&sum, b.data() + b.size() - 8, 8);
        if (sum != h) throw std::runtime_error("checksum does not match");
      } else if (ext == ".csv") {
        // Whole lines only, each with the header's number of fields (no field holds a comma).
        const std::string text = readFile(p);
        if (text.empty() || text.back() != '\n') throw std::runtime_error("does not end with a whole line");
        std::istringstream in(text);
        std::string line;
        std::getline(in, line);
        const auto fields = std::count(line.begin(), line.end(), ',');
        while (std::getline(in, line))
          if (std::count(line.begin(), line.end(), ',') != fields) throw std::runtime_error("a short row: " + line);
      } else if (name != "run.lock") {
        throw std::runtime_error("a file the test does not know how to check");
      }
    } catch (const std::exception& ex) {
      bad += p.string() + ": " + ex.what() + "\n";
    }
  }
  return bad;
}

}  // namespace

TEST(CrashAtAnyPoint, EveryKillLeavesParsableFilesAndResumesIntoTheSameRun) {
  // The first run fills the oracle cache; the reference run, with the cache, counts the events
  // every swept run makes.
  const fs::path warm = workDir() / "warm", whole = workDir() / "whole", count = workDir() / "count";
  ASSERT_EQ(run(exploreArgs(warm), env({}), workDir() / "warm.log"), 0) << readFile(workDir() / "warm.log");
  ASSERT_EQ(run(exploreArgs(whole), env({"NBV_FAULT_COUNT_FILE=" + count.string()}), workDir() / "whole.log"), 0)
      << readFile(workDir() / "whole.log");
  const int events = std::stoi(readFile(count));
  ASSERT_GT(events, 10) << "the shim saw no writes: is it preloaded?";
  ASSERT_EQ(json::parse(readFile(whole / "summary.json"))["iterations"], 2);

  int resumed = 0, refused = 0, finished = 0;
  for (int k = 1; k <= events; ++k) {
    SCOPED_TRACE("killed at event " + std::to_string(k) + " of " + std::to_string(events));
    const fs::path out = workDir() / ("k" + std::to_string(k));
    const fs::path log = out.string() + ".log";
    ASSERT_EQ(run(exploreArgs(out), env({"NBV_FAULT_AT=" + std::to_string(k), "NBV_FAULT_ACTION=kill"}), log), 128 + SIGKILL)
        << readFile(log);
    if (!fs::exists(out)) {  // killed before the directory was made
      ++refused;
      continue;
    }
    EXPECT_EQ(unparsable(out), "");
    const bool checkpointed = fs::exists(out / "checkpoint" / "state.json");
    const std::string status =
        fs::exists(out / "summary.json") ? json::parse(readFile(out / "summary.json")).value("status", "") : "";
    const int code = run({"explore", "--resume", out.string(), "--quiet", "--no-report"}, env({}), out.string() + ".r.log");
    if (status == "ok") {
      // Killed after the summary said done (in a last rename): the run is complete already.
      EXPECT_EQ(code, 2) << readFile(out.string() + ".r.log");
      ++finished;
    } else if (checkpointed) {
      ASSERT_EQ(code, 0) << readFile(out.string() + ".r.log");
      ++resumed;
    } else {
      EXPECT_EQ(code, 2) << readFile(out.string() + ".r.log");
      ++refused;
      fs::remove_all(out);
      continue;
    }
    EXPECT_EQ(readFile(out / "final.bt"), readFile(whole / "final.bt"));
    EXPECT_EQ(readFile(out / "poses.csv"), readFile(whole / "poses.csv"));
    EXPECT_EQ(unparsable(out), "");
    fs::remove_all(out);
  }
  std::printf("%d kill points: %d resumed into the same run, %d refused before the first checkpoint, %d already complete\n",
              events, resumed, refused, finished);
  EXPECT_GT(resumed, 0);
}

namespace {

bool anyTemporary(const fs::path& dir) {
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().filename().string().find(".tmp") != std::string::npos) return true;
  return false;
}

struct IoSweep {
  int events = 0, resumed = 0, refused = 0, recorded = 0;
};

// Every k of a run: the k-th write or rename fails with `action` (NBV_FAULT_ACTION).
IoSweep sweepFailedWrites(const std::string& action) {
  const fs::path warm = workDir() / "io_warm", whole = workDir() / "io_whole", count = workDir() / "io_count";
  IoSweep sweep;
  if (!fs::exists(whole)) {
    EXPECT_EQ(run(exploreArgs(warm), env({}), workDir() / "io_warm.log"), 0);
    EXPECT_EQ(run(exploreArgs(whole), env({"NBV_FAULT_COUNT_FILE=" + count.string()}), workDir() / "io_whole.log"), 0);
  }
  sweep.events = std::stoi(readFile(count));
  for (int k = 1; k <= sweep.events; ++k) {
    SCOPED_TRACE(action + " at event " + std::to_string(k) + " of " + std::to_string(sweep.events));
    const fs::path out = workDir() / ("io_" + action + std::to_string(k));
    const fs::path log = out.string() + ".log";
    EXPECT_EQ(run(exploreArgs(out), env({"NBV_FAULT_AT=" + std::to_string(k), "NBV_FAULT_ACTION=" + action}), log), 1)
        << readFile(log);
    const std::string printed = readFile(log);
    EXPECT_NE(printed.find(action == "eio" ? "Input/output error" : "No space left on device"), std::string::npos)
        << printed;
    EXPECT_FALSE(anyTemporary(out));
    EXPECT_EQ(unparsable(out), "");
    const std::string status =
        fs::exists(out / "summary.json") ? json::parse(readFile(out / "summary.json")).value("status", "") : "";
    // A transient error leaves the summary saying so (unless it hit the directory's set-up, before
    // any summary existed); a full disk cannot take that write either.
    if (action == "eio" && !status.empty()) {
      EXPECT_EQ(status, "io_error");
      sweep.recorded += status == "io_error";
    }
    const int code = run({"explore", "--resume", out.string(), "--quiet", "--no-report"}, env({}), out.string() + ".r.log");
    if (fs::exists(out / "checkpoint" / "state.json") && (status == "running" || status == "io_error")) {
      EXPECT_EQ(code, 0) << readFile(out.string() + ".r.log");
      EXPECT_EQ(readFile(out / "final.bt"), readFile(whole / "final.bt"));
      EXPECT_EQ(readFile(out / "poses.csv"), readFile(whole / "poses.csv"));
      ++sweep.resumed;
    } else {
      EXPECT_EQ(code, 2) << readFile(out.string() + ".r.log");  // failed before its first checkpoint
      ++sweep.refused;
    }
    fs::remove_all(out);
  }
  std::printf("%s at each of %d writes: %d resumed into the same run, %d refused before the first checkpoint, "
              "%d summaries said io_error\n",
              action.c_str(), sweep.events, sweep.resumed, sweep.refused, sweep.recorded);
  return sweep;
}

}  // namespace

TEST(IoErrorAtAnyPoint, ATransientEioIsIoErrorInTheSummaryAndResumesIntoTheSameRun) {
  const IoSweep s = sweepFailedWrites("eio");
  EXPECT_GT(s.resumed, 0);
  EXPECT_GT(s.recorded, 0);
}

TEST(IoErrorAtAnyPoint, AFullDiskExitsOneLeavingNoTemporaryAndResumesIntoTheSameRun) {
  const IoSweep s = sweepFailedWrites("enospc");
  EXPECT_GT(s.resumed, 0);
}

// A report that cannot be written (ENOSPC on report.html only) is recorded in summary.json and
// makes the exit non-zero; the run itself is complete.
TEST(ReportFailure, IsInTheSummaryAndTheExitCode) {
  const fs::path out = workDir() / "report_fails";
  std::vector<std::string> args = exploreArgs(out);
  args.erase(std::find(args.begin(), args.end(), "--no-report"));
  const fs::path log = out.string() + ".log";
  EXPECT_EQ(run(args, env({"NBV_FAULT_AT=1", "NBV_FAULT_ACTION=enospc", "NBV_FAULT_PATH=report.html"}), log), 1)
      << readFile(log);
  const json s = json::parse(readFile(out / "summary.json"));
  EXPECT_EQ(s["status"], "ok");
  ASSERT_TRUE(s.contains("report_error"));
  EXPECT_NE(s["report_error"].get<std::string>().find("No space left on device"), std::string::npos) << s["report_error"];
  EXPECT_FALSE(fs::exists(out / "report.html"));
  EXPECT_FALSE(anyTemporary(out));
}

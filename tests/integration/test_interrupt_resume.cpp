// SIGINT/SIGTERM on a running `nbv explore`: the run stops at a safe point, keeps every file
// complete (status "interrupted", final.bt, iterations.csv, report.html), exits 130/143, and
// `nbv explore --resume` finishes it into exactly the run an uninterrupted process makes; a second
// signal, a signal during the set-up, and a run directory held by another run.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const std::string kSrc = NBV_SOURCE_DIR;
const std::string kNbv = NBV_BINARY;

fs::path freshDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("nbv_resume_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  return d;
}

// The end-to-end tests' fast settings, with the stop rules that could end the run early switched
// off: the run always takes kIterations iterations, so a signal sent after iteration 0 or 1
// always lands while the loop is still running, never in a run that is already finishing.
constexpr int kIterations = 5;

fs::path configFile() {
  static const fs::path f = [] {
    const fs::path p = fs::temp_directory_path() / ("nbv_resume_" + std::to_string(::getpid()) + "_config.yaml");
    std::ofstream(p) << "seed: 7\nsampling:\n  n_candidates: 40\nstop:\n  max_iterations: " << kIterations
                     << "\n  score_threshold: 0.0\n  stall_iterations: 0\noracle:\n  n_poses: 40\n";
    return p;
  }();
  return f;
}

std::vector<std::string> exploreArgs(const fs::path& out) {
  return {kNbv, "explore", "--scene", kSrc + "/tests/data/scene_small.yaml", "--config",
          configFile().string(), "--seed", "5", "--quiet", "--out", out.string()};
}

// `env`: NAME=value settings of the child only (the test hook NBV_TEST_HOLD).
pid_t spawn(const std::vector<std::string>& args, const fs::path& log, const std::vector<std::string>& env = {}) {
  const pid_t pid = fork();
  if (pid == 0) {
    for (const auto& e : env) putenv(const_cast<char*>(e.c_str()));
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

int waitExit(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

int runToEnd(const std::vector<std::string>& args, const fs::path& log) { return waitExit(spawn(args, log)); }

// Sends `sig` once the run has written iteration `k`'s file; false when the run ended first.
bool signalAfterIteration(pid_t pid, const fs::path& out, int k, int sig) {
  char name[32];
  std::snprintf(name, sizeof name, "iter_%03d.json", k);
  for (int i = 0; i < 6000; ++i) {
    if (fs::exists(out / "iterations" / name)) {
      kill(pid, sig);
      return true;
    }
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

json readJson(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// summary.json without what depends on the clock.
json untimed(json j) {
  const std::regex timing("(time|_s$|_ms$)");
  if (j.is_object()) {
    json out = json::object();
    for (auto it = j.begin(); it != j.end(); ++it)
      if (!std::regex_search(it.key(), timing)) out[it.key()] = untimed(it.value());
    return out;
  }
  if (j.is_array()) {
    json out = json::array();
    for (const auto& v : j) out.push_back(untimed(v));
    return out;
  }
  return j;
}

class InterruptResume : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    whole_ = freshDir("whole");
    auto args = exploreArgs(whole_);
    args.push_back("--no-report");
    ASSERT_EQ(runToEnd(args, whole_.string() + ".log"), 0) << readFile(whole_.string() + ".log");
    ASSERT_EQ(readJson(whole_ / "summary.json")["iterations"], kIterations);
  }
  static fs::path whole_;

  void expectSameRunAsWhole(const fs::path& dir) {
    EXPECT_EQ(readFile(dir / "final.bt"), readFile(whole_ / "final.bt"));
    EXPECT_EQ(readFile(dir / "poses.csv"), readFile(whole_ / "poses.csv"));
    const json a = untimed(readJson(dir / "summary.json")), b = untimed(readJson(whole_ / "summary.json"));
    EXPECT_EQ(a, b) << "summary.json differs (timings excluded)";
    const int iterations = b["iterations"].get<int>();
    for (int i = 0; i < iterations; ++i) {
      char name[32];
      std::snprintf(name, sizeof name, "iter_%03d.json", i);
      EXPECT_EQ(readJson(dir / "iterations" / name), readJson(whole_ / "iterations" / name)) << name;
    }
  }
};
fs::path InterruptResume::whole_;

TEST_F(InterruptResume, SigintKeepsACompleteRunDirectoryAndResumesIntoTheSameRun) {
  const fs::path out = freshDir("int");
  const pid_t pid = spawn(exploreArgs(out), out.string() + ".log");
  ASSERT_TRUE(signalAfterIteration(pid, out, 1, SIGINT)) << "the run ended before iteration 1";
  EXPECT_EQ(waitExit(pid), 130) << readFile(out.string() + ".log");

  const json s = readJson(out / "summary.json");
  EXPECT_EQ(s["status"], "interrupted");
  EXPECT_EQ(s["stop_reason"], "interrupted");
  const int done = s["iterations"].get<int>();
  EXPECT_GE(done, 2);
  EXPECT_TRUE(fs::exists(out / "final.bt"));
  EXPECT_TRUE(fs::exists(out / "report.html"));
  // iterations.csv holds the header and one row per iteration done; no temporary is left.
  std::ifstream csv(out / "iterations.csv");
  int lines = 0;
  for (std::string l; std::getline(csv, l);) ++lines;
  EXPECT_EQ(lines, done + 1);
  for (const auto& e : fs::recursive_directory_iterator(out))
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
  // The checkpoint is a chain (nbv-checkpoint/2): the full snapshot of the first frame, then a
  // delta per iteration; the resume replays it.
  const json state = readJson(out / "checkpoint" / "state.json");
  ASSERT_EQ(state["chain"].size(), static_cast<std::size_t>(std::min(done, 9)) + 1) << state["chain"];
  EXPECT_EQ(state["chain"][1], "delta_1.nbvc");

  ASSERT_EQ(runToEnd({kNbv, "explore", "--resume", out.string(), "--quiet", "--no-report"}, out.string() + ".resume.log"), 0)
      << readFile(out.string() + ".resume.log");
  expectSameRunAsWhole(out);
}

TEST_F(InterruptResume, SigtermExits143AndResumesTooEvenTwice) {
  const fs::path out = freshDir("term");
  pid_t pid = spawn(exploreArgs(out), out.string() + ".log");
  ASSERT_TRUE(signalAfterIteration(pid, out, 0, SIGTERM));
  EXPECT_EQ(waitExit(pid), 143) << readFile(out.string() + ".log");
  EXPECT_EQ(readJson(out / "summary.json")["status"], "interrupted");
  // Interrupt the resumed run as well, then finish it.
  const int first = readJson(out / "summary.json")["iterations"].get<int>();
  pid = spawn({kNbv, "explore", "--resume", out.string(), "--quiet", "--no-report"}, out.string() + ".r1.log");
  ASSERT_LT(first + 2, kIterations);
  ASSERT_TRUE(signalAfterIteration(pid, out, first, SIGTERM));
  EXPECT_EQ(waitExit(pid), 143) << readFile(out.string() + ".r1.log");
  ASSERT_EQ(runToEnd({kNbv, "explore", "--resume", out.string(), "--quiet", "--no-report"}, out.string() + ".r2.log"), 0)
      << readFile(out.string() + ".r2.log");
  expectSameRunAsWhole(out);
}

// The test hook NBV_TEST_HOLD (cmd_explore.cpp) holds the loop at a stage boundary and says so on
// stderr; returns false when the run ended or never got there.
bool waitUntilHeld(pid_t pid, const fs::path& log) {
  for (int i = 0; i < 3000; ++i) {
    if (readFile(log).find("test hook: holding") != std::string::npos) return true;
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

bool anyTemporary(const fs::path& dir) {
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().filename().string().find(".tmp") != std::string::npos) return true;
  return false;
}

// One signal while the loop stands before iteration 1's plan stage: the loop plans (a stage is
// never cut short), stops at the next boundary and drops the unfinished iteration; the run is
// interrupted after exactly iteration 0, and resumes into the uninterrupted run.
TEST_F(InterruptResume, AFirstSignalAtAHeldStageStopsAtTheNextBoundary) {
  const fs::path out = freshDir("held_once"), log = out.string() + ".log";
  const pid_t pid = spawn(exploreArgs(out), log, {"NBV_TEST_HOLD=1:plan:1"});
  ASSERT_TRUE(waitUntilHeld(pid, log)) << readFile(log);
  kill(pid, SIGINT);
  EXPECT_EQ(waitExit(pid), 130) << readFile(log);
  const json s = readJson(out / "summary.json");
  EXPECT_EQ(s["status"], "interrupted");
  EXPECT_EQ(s["iterations"], 1);
  EXPECT_FALSE(fs::exists(out / "iterations" / "iter_001.json"));
  EXPECT_TRUE(fs::exists(out / "final.bt"));
  EXPECT_EQ(readJson(out / "checkpoint" / "state.json")["loop"]["summary"]["iterations"], 1);
  EXPECT_FALSE(anyTemporary(out));
  ASSERT_EQ(runToEnd({kNbv, "explore", "--resume", out.string(), "--quiet", "--no-report"}, out.string() + ".r.log"), 0)
      << readFile(out.string() + ".r.log");
  expectSameRunAsWhole(out);
}

// A second signal exits at once (exit 128 + signal, no handler work): the first asked for a stop
// that the held loop never reached, so summary.json still says running, no final.bt or report is
// written, the checkpoint is iteration 0's, no temporary is left, and the run resumes from it
// into the uninterrupted run.
TEST_F(InterruptResume, ASecondSignalAtAHeldStageExitsAtOnceLeavingTheLastCheckpoint) {
  for (const int sig : {SIGINT, SIGTERM}) {
    SCOPED_TRACE(sig == SIGINT ? "SIGINT" : "SIGTERM");
    const fs::path out = freshDir(sig == SIGINT ? "twice_int" : "twice_term"), log = out.string() + ".log";
    const pid_t pid = spawn(exploreArgs(out), log, {"NBV_TEST_HOLD=1:plan:2"});
    ASSERT_TRUE(waitUntilHeld(pid, log)) << readFile(log);
    kill(pid, sig);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the first is handled (the loop stays held)
    kill(pid, sig);
    EXPECT_EQ(waitExit(pid), 128 + sig) << readFile(log);
    const json s = readJson(out / "summary.json");
    EXPECT_EQ(s["status"], "running");
    EXPECT_EQ(s["iterations"], 1);
    EXPECT_FALSE(fs::exists(out / "final.bt"));
    EXPECT_FALSE(fs::exists(out / "report.html"));
    EXPECT_EQ(readJson(out / "checkpoint" / "state.json")["loop"]["summary"]["iterations"], 1);
    EXPECT_FALSE(anyTemporary(out));
    ASSERT_EQ(runToEnd({kNbv, "explore", "--resume", out.string(), "--quiet", "--no-report"}, out.string() + ".r.log"),
              0)
        << readFile(out.string() + ".r.log");
    expectSameRunAsWhole(out);
  }
}

// SIGTERM during the set-up, while the coverage oracle is computed (held there by the test hook,
// the cache off so that it is computed): the oracle stops at its next batch, and summary.json
// says interrupted, with no checkpoint. --resume refuses it (nothing to resume); a new run on the
// same --out starts without --force (it holds nothing to keep).
TEST_F(InterruptResume, SigtermDuringTheSetUpWritesAnInterruptedSummary) {
  const fs::path out = freshDir("setup"), log = out.string() + ".log";
  std::vector<std::string> args = exploreArgs(out);
  args.erase(std::find(args.begin(), args.end(), "--quiet"));
  args.push_back("--no-oracle-cache");
  const pid_t pid = spawn(args, log, {"NBV_TEST_HOLD=0:oracle:1"});
  ASSERT_TRUE(waitUntilHeld(pid, log)) << readFile(log);
  kill(pid, SIGTERM);
  EXPECT_EQ(waitExit(pid), 143) << readFile(log);
  EXPECT_EQ(readFile(log).find("observable voxels from"), std::string::npos) << "the oracle ran to its end: " << readFile(log);
  const json s = readJson(out / "summary.json");
  EXPECT_EQ(s["status"], "interrupted");
  EXPECT_EQ(s["stop_reason"], "interrupted");
  EXPECT_EQ(s["iterations"], 0);
  EXPECT_FALSE(fs::exists(out / "checkpoint"));
  EXPECT_FALSE(anyTemporary(out));
  EXPECT_EQ(runToEnd({kNbv, "explore", "--resume", out.string(), "--quiet"}, out.string() + ".r.log"), 2);
  EXPECT_NE(readFile(out.string() + ".r.log").find("no checkpoint"), std::string::npos) << readFile(out.string() + ".r.log");
  std::vector<std::string> again = exploreArgs(out);
  again.push_back("--no-report");
  ASSERT_EQ(runToEnd(again, out.string() + ".again.log"), 0) << readFile(out.string() + ".again.log");
  expectSameRunAsWhole(out);
}

// A run directory belongs to one run: while a run holds --out (held by the test hook), a second
// run on it and a --resume of it are refused naming the directory and the holder's pid, and
// write nothing there; once it is interrupted, a new run on it is refused unless --force.
TEST_F(InterruptResume, ARunDirectoryHeldByARunIsRefusedNamingItsPid) {
  const fs::path out = freshDir("held_dir"), log = out.string() + ".log";
  const pid_t pid = spawn(exploreArgs(out), log, {"NBV_TEST_HOLD=1:sample:1"});
  ASSERT_TRUE(waitUntilHeld(pid, log)) << readFile(log);
  const std::string iter0 = readFile(out / "iterations" / "iter_000.json");
  const std::vector<std::vector<std::string>> others = {
      exploreArgs(out), {kNbv, "explore", "--resume", out.string(), "--quiet", "--no-report"}};
  for (const auto& args : others) {
    const fs::path other_log = out.string() + ".other.log";
    EXPECT_EQ(runToEnd(args, other_log), 2) << readFile(other_log);
    const std::string m = readFile(other_log);
    EXPECT_NE(m.find(out.string()), std::string::npos) << m;
    EXPECT_NE(m.find("pid " + std::to_string(pid)), std::string::npos) << m;
  }
  EXPECT_EQ(readFile(out / "iterations" / "iter_000.json"), iter0);  // the holder's files
  kill(pid, SIGINT);
  ASSERT_EQ(waitExit(pid), 130) << readFile(log);
  EXPECT_EQ(readJson(out / "summary.json")["status"], "interrupted");

  EXPECT_EQ(runToEnd(exploreArgs(out), out.string() + ".new.log"), 2);
  const std::string m = readFile(out.string() + ".new.log");
  EXPECT_NE(m.find("status 'interrupted', 1 iterations"), std::string::npos) << m;
  EXPECT_NE(m.find("--force"), std::string::npos) << m;
  std::vector<std::string> forced = exploreArgs(out);
  forced.push_back("--force");
  forced.push_back("--no-report");
  ASSERT_EQ(runToEnd(forced, out.string() + ".force.log"), 0) << readFile(out.string() + ".force.log");
  expectSameRunAsWhole(out);
}

TEST_F(InterruptResume, AFinishedRunIsNotResumedAndResumeTakesNoOtherRunOptions) {
  EXPECT_EQ(runToEnd({kNbv, "explore", "--resume", whole_.string(), "--quiet"}, whole_.string() + ".again.log"), 2);
  EXPECT_NE(readFile(whole_.string() + ".again.log").find("only an interrupted or killed run"), std::string::npos);
  EXPECT_EQ(runToEnd({kNbv, "explore", "--resume", whole_.string(), "--seed", "3"}, whole_.string() + ".opt.log"), 2);
  EXPECT_NE(readFile(whole_.string() + ".opt.log").find("--resume"), std::string::npos);
  const fs::path none = freshDir("none");
  fs::create_directories(none);
  EXPECT_EQ(runToEnd({kNbv, "explore", "--resume", none.string()}, none.string() + ".log"), 2);
  EXPECT_FALSE(fs::exists(none / "summary.json"));  // nothing written into a directory that was not a run
}

void writeFile(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

// --resume continues only the run that began: an edited config.yaml or scene (or its robot) is
// refused naming what changed, and so is --no-oracle (coverage judged for half a run is no
// figure); with everything restored the same directory resumes and finishes.
TEST_F(InterruptResume, AnEditedConfigOrSceneOrNoOracleIsRefusedNamingWhatChanged) {
  const fs::path out = freshDir("edited");
  const fs::path scene = freshDir("edited_scene.yaml");
  fs::copy_file(kSrc + "/tests/data/scene_small.yaml", scene);
  std::vector<std::string> args = exploreArgs(out);
  args[3] = scene.string();
  const pid_t pid = spawn(args, out.string() + ".log");
  ASSERT_TRUE(signalAfterIteration(pid, out, 0, SIGTERM));
  ASSERT_EQ(waitExit(pid), 143) << readFile(out.string() + ".log");
  const std::vector<std::string> resume = {kNbv, "explore", "--resume", out.string(), "--quiet", "--no-report"};
  const std::string config = readFile(out / "config.yaml"), scene_text = readFile(scene);

  const std::regex candidates("n_candidates: 40");
  ASSERT_TRUE(std::regex_search(config, candidates));
  writeFile(out / "config.yaml", std::regex_replace(config, candidates, "n_candidates: 41"));
  EXPECT_EQ(runToEnd(resume, out.string() + ".c.log"), 2);
  const std::string c_log = readFile(out.string() + ".c.log");
  EXPECT_NE(c_log.find("sampling.n_candidates"), std::string::npos) << c_log;
  EXPECT_NE(c_log.find("was 40, now 41"), std::string::npos) << c_log;
  writeFile(out / "config.yaml", config);

  const std::regex box("size_m: \\[0.2, 0.15, 0.2\\]");
  ASSERT_TRUE(std::regex_search(scene_text, box));
  writeFile(scene, std::regex_replace(scene_text, box, "size_m: [0.2, 0.15, 0.25]"));
  EXPECT_EQ(runToEnd(resume, out.string() + ".s.log"), 2);
  const std::string s_log = readFile(out.string() + ".s.log");
  EXPECT_NE(s_log.find("the scene or its robot changed since the run started"), std::string::npos) << s_log;
  EXPECT_NE(s_log.find(scene.string()), std::string::npos) << s_log;
  writeFile(scene, scene_text);

  std::vector<std::string> no_oracle = resume;
  no_oracle.push_back("--no-oracle");
  EXPECT_EQ(runToEnd(no_oracle, out.string() + ".o.log"), 2);
  EXPECT_NE(readFile(out.string() + ".o.log").find("--no-oracle"), std::string::npos);

  EXPECT_EQ(readJson(out / "summary.json")["status"], "interrupted");  // the refusals wrote nothing
  ASSERT_EQ(runToEnd(resume, out.string() + ".r.log"), 0) << readFile(out.string() + ".r.log");
  const json s = readJson(out / "summary.json");
  EXPECT_EQ(s["status"], "ok");
  EXPECT_GT(s["observable_voxels"].get<int>(), 0);
  EXPECT_FALSE(s["observable_known_fraction"].is_null());
}

}  // namespace

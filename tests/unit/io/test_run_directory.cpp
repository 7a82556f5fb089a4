// A run directory belongs to one run (io::claimNewRunDirectory, claimRunDirectoryToResume): a held
// directory is refused naming its holder's pid, the kernel drops a dead holder's lock, and a new
// run writes only an empty directory or the start of a run that left nothing to keep, unless
// --force deletes a run directory (never one that is not a run's).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "nbv/core/error.hpp"
#include "nbv/io/run_directory.hpp"

namespace nbv::io {
namespace {
namespace fs = std::filesystem;

fs::path freshDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("nbv_test_rundir_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  return d;
}

void writeFile(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

// The message of the InputError `f` throws; fails the test when it throws nothing.
template <typename F>
std::string refusal(F f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError";
  return {};
}

std::set<std::string> entries(const fs::path& dir) {
  std::set<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.insert(e.path().filename().string());
  return out;
}

// What an interrupted run with two iterations leaves.
void writeRun(const fs::path& dir, int iterations, const std::string& status) {
  writeFile(dir / "summary.json", R"({"format": "nbv-run/1", "status": ")" + status + R"(", "scene": "s", "seed": 3,
                                   "iterations": )" + std::to_string(iterations) + "}");
  writeFile(dir / "config.yaml", "seed: 3\n");
  fs::create_directories(dir / "iterations");
  if (iterations > 0) {
    writeFile(dir / "iterations" / "iter_000.json", "{}");
    writeFile(dir / "checkpoint" / "state.json", "{}");
  }
}

}  // namespace

TEST(RunDirectory, ASecondClaimIsRefusedNamingTheDirectoryAndTheHoldersPidUntilTheHolderDies) {
  const fs::path dir = freshDir("held");
  int ready[2];
  ASSERT_EQ(pipe(ready), 0);
  const pid_t child = fork();
  if (child == 0) {
    {
      const RunDirectoryLock lock = claimNewRunDirectory(dir.string(), false);
      writeFile(dir / "summary.json", R"({"format": "nbv-run/1", "status": "running", "iterations": 0})");
      (void)!write(ready[1], "x", 1);
      for (;;) pause();  // holds the lock until killed
    }
  }
  char c;
  ASSERT_EQ(read(ready[0], &c, 1), 1);
  const std::string pid = "pid " + std::to_string(child);
  for (const bool force : {false, true}) {
    const std::string m = refusal([&] { claimNewRunDirectory(dir.string(), force); });
    EXPECT_NE(m.find(dir.string()), std::string::npos) << m;
    EXPECT_NE(m.find(pid), std::string::npos) << m;
  }
  const std::string m = refusal([&] { claimRunDirectoryToResume(dir.string()); });
  EXPECT_NE(m.find(pid), std::string::npos) << m;
  EXPECT_TRUE(fs::exists(dir / "summary.json"));  // a refusal deletes nothing, --force or not

  // A killed holder leaves no stale lock: the kernel dropped it with the process.
  kill(child, SIGKILL);
  waitpid(child, nullptr, 0);
  RunDirectoryLock lock = claimRunDirectoryToResume(dir.string());
  EXPECT_TRUE(lock.held());
  // Within one process too, two claims are two holders.
  EXPECT_NE(refusal([&] { claimRunDirectoryToResume(dir.string()); }).find("pid " + std::to_string(::getpid())),
            std::string::npos);
  lock = RunDirectoryLock();
  EXPECT_TRUE(claimRunDirectoryToResume(dir.string()).held());
}

TEST(RunDirectory, ANewRunWritesOnlyAnEmptyDirectoryOrTheStartOfARunThatLeftNothing) {
  // No directory, an empty one: created, claimed.
  const fs::path none = freshDir("none");
  EXPECT_TRUE(claimNewRunDirectory(none.string(), false).held());
  EXPECT_EQ(entries(none), std::set<std::string>{kRunLockFile});
  EXPECT_TRUE(claimNewRunDirectory(none.string(), false).held());  // run.lock alone is empty

  // A run refused for bad input (or interrupted in its set-up) left summary.json with 0
  // iterations, config.yaml, an empty iterations/ and a temporary: nothing to keep, removed.
  const fs::path start = freshDir("start");
  writeRun(start, 0, "failed");
  writeFile(start / "summary.json.tmp.1.0", "{");
  EXPECT_TRUE(claimNewRunDirectory(start.string(), false).held());
  EXPECT_EQ(entries(start), std::set<std::string>{kRunLockFile});
}

TEST(RunDirectory, ARunWithResultsIsRefusedUnlessForceDeletesIt) {
  const fs::path dir = freshDir("results");
  writeRun(dir, 2, "interrupted");
  const std::string m = refusal([&] { claimNewRunDirectory(dir.string(), false); });
  EXPECT_NE(m.find(dir.string()), std::string::npos) << m;
  EXPECT_NE(m.find("status 'interrupted', 2 iterations"), std::string::npos) << m;
  EXPECT_NE(m.find("--resume"), std::string::npos) << m;
  EXPECT_NE(m.find("--force"), std::string::npos) << m;
  EXPECT_TRUE(fs::exists(dir / "checkpoint" / "state.json"));  // refused: untouched
  // The start of a run beside a checkpoint is no unstarted run either.
  const fs::path odd = freshDir("odd");
  writeRun(odd, 0, "running");
  writeFile(odd / "checkpoint" / "state.json", "{}");
  EXPECT_NE(refusal([&] { claimNewRunDirectory(odd.string(), false); }).find("--force"), std::string::npos);

  EXPECT_TRUE(claimNewRunDirectory(dir.string(), true).held());
  EXPECT_EQ(entries(dir), std::set<std::string>{kRunLockFile});
}

TEST(RunDirectory, ADirectoryThatIsNoRunsIsNeverWrittenNorDeleted) {
  const fs::path dir = freshDir("foreign");
  writeFile(dir / "thesis.tex", "precious");
  for (const bool force : {false, true}) {
    const std::string m = refusal([&] { claimNewRunDirectory(dir.string(), force); });
    EXPECT_NE(m.find(dir.string()), std::string::npos) << m;
    EXPECT_NE(m.find("'thesis.tex'"), std::string::npos) << m;
    EXPECT_NE(m.find("not a run directory"), std::string::npos) << m;
  }
  EXPECT_EQ(entries(dir), std::set<std::string>{"thesis.tex"});  // not even a run.lock
  // A summary.json that is not nbv's does not make a run directory.
  writeFile(dir / "summary.json", R"({"format": "something else", "iterations": 0})");
  EXPECT_NE(refusal([&] { claimNewRunDirectory(dir.string(), true); }).find("not a run directory"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "thesis.tex"));

  const fs::path file = freshDir("a_file");
  writeFile(file, "x");
  EXPECT_NE(refusal([&] { claimNewRunDirectory(file.string(), true); }).find("is not a directory"), std::string::npos);
  EXPECT_NE(refusal([&] { claimRunDirectoryToResume(freshDir("nothing").string()); }).find("no summary.json"),
            std::string::npos);
}

}  // namespace nbv::io

// writeFileAtomically under injected failures: each failure throws naming the file, leaves the
// old content (or no file) in place and no temporary behind; concurrent writers never mix.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "nbv/core/atomic_file.hpp"
#include "nbv/core/error.hpp"

namespace fs = std::filesystem;
using nbv::writeFileAtomically;

namespace {

fs::path freshDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("nbv_atomic_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Every entry of `dir` except the expected ones: a temporary left behind shows up here.
std::vector<std::string> leftovers(const fs::path& dir, const std::vector<std::string>& expected) {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string rel = fs::relative(e.path(), dir).string();
    bool known = false;
    for (const auto& x : expected) known = known || rel == x || rel.rfind(x + "/", 0) == 0;
    if (!known) out.push_back(rel);
  }
  return out;
}

// The message of the IoError `f` throws (a system failure, never bad input); fails the test when
// it throws nothing else.
template <typename F>
std::string ioError(F f) {
  try {
    f();
  } catch (const nbv::IoError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no IoError";
  return {};
}

}  // namespace

TEST(AtomicFile, WritesAndReplacesWholeFilesCreatingParents) {
  const fs::path d = freshDir("ok");
  const fs::path f = d / "a" / "b" / "file.json";
  writeFileAtomically(f.string(), "first\n");
  EXPECT_EQ(readFile(f), "first\n");
  writeFileAtomically(f.string(), std::string("second\0binary", 13));
  EXPECT_EQ(readFile(f), std::string("second\0binary", 13));
  writeFileAtomically(f.string(), "");
  EXPECT_TRUE(fs::exists(f));
  EXPECT_EQ(fs::file_size(f), 0u);
  EXPECT_EQ(leftovers(d, {"a"}), std::vector<std::string>{});
}

TEST(AtomicFile, AFailedWriteKeepsTheOldFileAndLeavesNoTemporary) {
  // A file size limit makes write() fail with EFBIG part way through, as a full disk fails it
  // with ENOSPC (SIGXFSZ ignored so the process sees the error instead of dying).
  const fs::path d = freshDir("efbig");
  const fs::path f = d / "state.json";
  writeFileAtomically(f.string(), "old\n");
  struct rlimit saved {};
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &saved), 0);
  const auto old_handler = signal(SIGXFSZ, SIG_IGN);
  struct rlimit small = saved;
  small.rlim_cur = 4096;
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
  const std::string msg = ioError([&] { writeFileAtomically(f.string(), std::string(1 << 20, 'x')); });
  setrlimit(RLIMIT_FSIZE, &saved);
  signal(SIGXFSZ, old_handler);
  EXPECT_NE(msg.find(f.string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("write failed"), std::string::npos) << msg;
  EXPECT_NE(msg.find(std::strerror(EFBIG)), std::string::npos) << msg;  // the system's cause
  EXPECT_EQ(readFile(f), "old\n");
  EXPECT_EQ(leftovers(d, {"state.json"}), std::vector<std::string>{});
}

TEST(AtomicFile, ATargetThatCannotBeReplacedKeepsItAndLeavesNoTemporary) {
  const fs::path d = freshDir("rename");
  fs::create_directories(d / "report.html" / "in_the_way");
  const std::string msg = ioError([&] { writeFileAtomically((d / "report.html").string(), "<html>"); });
  EXPECT_NE(msg.find((d / "report.html").string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("cannot replace the file"), std::string::npos) << msg;
  EXPECT_TRUE(fs::is_directory(d / "report.html" / "in_the_way"));
  EXPECT_EQ(leftovers(d, {"report.html"}), std::vector<std::string>{});
}

TEST(AtomicFile, AnUnopenableTemporaryOrAParentThatIsAFileIsNamed) {
  const fs::path d = freshDir("open");
  // The name fits NAME_MAX, its temporary (".tmp.<pid>.<n>" appended) does not.
  const fs::path long_name = d / std::string(250, 'n');
  std::string msg = ioError([&] { writeFileAtomically(long_name.string(), "x"); });
  EXPECT_NE(msg.find(long_name.string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("cannot open for writing"), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(long_name));

  std::ofstream(d / "plain") << "a file, not a directory";
  const fs::path under = d / "plain" / "x.json";
  msg = ioError([&] { writeFileAtomically(under.string(), "x"); });
  EXPECT_NE(msg.find(under.string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("cannot create its directory"), std::string::npos) << msg;
  EXPECT_EQ(readFile(d / "plain"), "a file, not a directory");
  EXPECT_EQ(leftovers(d, {"plain"}), std::vector<std::string>{});
}

TEST(AtomicFile, ConcurrentWritersOfOnePathNeverMixTheirBytes) {
  // Two writers (the oracle cache of two runs, say) each replace the file whole; a reader at any
  // moment sees one writer's complete content, never a blend or a truncated file.
  const fs::path d = freshDir("race");
  const fs::path f = d / "shared.bin";
  const std::string a(256 * 1024, 'a'), b(256 * 1024, 'b');
  writeFileAtomically(f.string(), a);
  std::vector<std::thread> writers;
  for (const std::string* text : {&a, &b})
    writers.emplace_back([&f, text] {
      for (int i = 0; i < 40; ++i) writeFileAtomically(f.string(), *text);
    });
  for (int reads = 0; reads < 200; ++reads) {
    const std::string seen = readFile(f);
    if (seen != a && seen != b) {
      ADD_FAILURE() << "read " << seen.size() << " bytes of a mixed or partial file";
      break;  // the writers are still joined below
    }
  }
  for (auto& t : writers) t.join();
  EXPECT_EQ(leftovers(d, {"shared.bin"}), std::vector<std::string>{});
}

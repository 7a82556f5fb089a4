#include "nbv/io/run_directory.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>

#include "nbv/core/error.hpp"

namespace nbv::io {
namespace fs = std::filesystem;

RunDirectoryLock::~RunDirectoryLock() {
  if (fd_ >= 0) ::close(fd_);
}

RunDirectoryLock& RunDirectoryLock::operator=(RunDirectoryLock&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = other.fd_;
    other.fd_ = -1;
  }
  return *this;
}

bool RunDirectoryLock::acquire(const std::string& dir, bool create) {
  const std::string file = (fs::path(dir) / kRunLockFile).string();
  const int fd = ::open(file.c_str(), O_RDWR | O_CLOEXEC | (create ? O_CREAT : 0), 0644);
  if (fd < 0) {
    if (!create && errno == ENOENT) return false;
    throw IoError(file, "cannot open the run directory's lock file", errno);
  }
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int e = errno;
    char buf[32] = {};
    const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
    ::close(fd);
    if (e != EWOULDBLOCK) throw IoError(file, "cannot lock the run directory", e);
    std::string pid = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string();
    while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
    throw InputError(dir, "", "another run is writing this directory (pid " + (pid.empty() ? std::string("unknown") : pid) +
                                  ", holding " + kRunLockFile + "); one directory holds one run: wait for it to end or "
                                  "choose another directory");
  }
  // The holder's pid, for the message a second claimant gets.
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
    const int e = errno;
    ::close(fd);
    throw IoError(file, "cannot write the run directory's lock file", e);
  }
  if (fd_ >= 0) ::close(fd_);
  fd_ = fd;
  return true;
}

namespace {

/// What a directory holds, for claimNewRunDirectory.
enum class Holds { Nothing, AnUnstartedRun, ARun, SomethingElse };

struct Contents {
  Holds holds = Holds::Nothing;
  std::string what;  ///< for the message: the run it holds, or an entry that is no run's
};

Contents contents(const fs::path& dir) {
  Contents c;
  std::error_code ec;
  bool only_start = true;
  std::string foreign;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name == kRunLockFile) continue;
    c.holds = Holds::SomethingElse;
    const bool start_entry = name == "summary.json" || name == "config.yaml" || name.find(".tmp.") != std::string::npos ||
                             (name == "iterations" && e.is_directory() && fs::is_empty(e.path(), ec));
    if (!start_entry) {
      only_start = false;
      if (foreign.empty()) foreign = name;
    }
  }
  if (ec) throw IoError(dir.string(), "cannot list the directory", ec.value());
  if (c.holds == Holds::Nothing) return c;
  // A run directory is one with an nbv summary.json.
  nlohmann::json summary;
  if (std::ifstream in(dir / "summary.json"); in) {
    summary = nlohmann::json::parse(in, nullptr, false);
    if (summary.is_discarded() || !summary.is_object() ||
        summary.value("format", "").rfind("nbv-run/", 0) != 0)
      summary = nlohmann::json();
  }
  const bool no_iterations = summary.is_null() || (summary.contains("iterations") && summary["iterations"] == 0);
  if (only_start && no_iterations) {
    c.holds = Holds::AnUnstartedRun;
    return c;
  }
  if (summary.is_null()) {
    c.what = "'" + foreign + "'";
    return c;
  }
  c.holds = Holds::ARun;
  c.what = "the run of scene '" + summary.value("scene", std::string("?")) + "', seed " +
           (summary.contains("seed") ? summary["seed"].dump() : std::string("?")) + ", status '" +
           summary.value("status", std::string("?")) + "', " +
           (summary.contains("iterations") ? summary["iterations"].dump() : std::string("?")) + " iterations";
  return c;
}

void removeAllBut(const fs::path& dir, const std::string& keep) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.path().filename() == keep) continue;
    fs::remove_all(e.path(), ec);
    if (ec) throw IoError(e.path().string(), "cannot remove (clearing the run directory)", ec.value());
  }
  if (ec) throw IoError(dir.string(), "cannot list the directory", ec.value());
}

/// Refuses (InputError) what a new run may not write into; true when it must be cleared first.
bool checkNewRunMayWrite(const std::string& dir, const Contents& c, bool force) {
  switch (c.holds) {
    case Holds::Nothing:
      return false;
    case Holds::AnUnstartedRun:
      return true;
    case Holds::ARun:
      if (force) return true;
      throw InputError(dir, "", "holds " + c.what + "; a new run writes only into an empty directory or its own. "
                                "Choose another directory, continue an interrupted run with --resume " + dir +
                                ", or delete it with --force");
    case Holds::SomethingElse:
      break;
  }
  throw InputError(dir, "", "is not empty (" + c.what + ") and is not a run directory (no nbv summary.json); a new run "
                            "writes only into an empty directory, and --force deletes only run directories");
}

}  // namespace

RunDirectoryLock claimNewRunDirectory(const std::string& dir, bool force) {
  const fs::path d(dir);
  std::error_code ec;
  if (fs::exists(d, ec) && !fs::is_directory(d, ec)) throw InputError(dir, "", "is not a directory");
  RunDirectoryLock lock;
  // A run that is writing the directory is named first, before its files are judged.
  if (fs::is_directory(d, ec)) {
    lock.acquire(dir, false);
    checkNewRunMayWrite(dir, contents(d), force);
  }
  fs::create_directories(d, ec);
  if (ec) throw IoError(dir, "cannot create the run directory", ec.value());
  if (!lock.held()) lock.acquire(dir, true);
  // Judged again under the lock: another run may have written it since.
  if (checkNewRunMayWrite(dir, contents(d), force)) removeAllBut(d, kRunLockFile);
  return lock;
}

RunDirectoryLock claimRunDirectoryToResume(const std::string& dir) {
  RunDirectoryLock lock;
  std::error_code ec;
  if (!fs::is_regular_file(fs::path(dir) / "summary.json", ec))
    throw InputError((fs::path(dir) / "summary.json").string(), "", "not a run directory to resume (no summary.json)");
  // A run from before the lock file existed has none: created now, it is held the same way.
  lock.acquire(dir, true);
  return lock;
}

std::optional<std::string> firstDifference(const nlohmann::json& a, const nlohmann::json& b, const std::string& at) {
  if (a.is_object() && b.is_object()) {
    for (const auto& [key, value] : a.items()) {
      const std::string path = at.empty() ? key : at + "." + key;
      if (!b.contains(key)) return path;
      if (auto d = firstDifference(value, b.at(key), path)) return d;
    }
    for (const auto& [key, value] : b.items())
      if (!a.contains(key)) return at.empty() ? key : at + "." + key;
    return std::nullopt;
  }
  if (a != b) return at.empty() ? std::string("(whole value)") : at;
  return std::nullopt;
}

ResumableRun openForResume(const std::string& dir) {
  const std::string summary_file = (std::filesystem::path(dir) / "summary.json").string();
  std::ifstream in(summary_file);
  if (!in) throw InputError(summary_file, "", "not a run directory to resume (no summary.json)");
  ResumableRun r;
  try {
    r.summary = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(summary_file, "", std::string("not valid JSON: ") + e.what());
  }
  const std::string status = r.summary.value("status", "");
  if (status != "running" && status != "interrupted" && status != "io_error")
    throw InputError(summary_file, "status",
                     "the run is '" + status + "', only an interrupted or killed run (or one stopped by an I/O error) resumes");
  r.dir = dir;
  r.config_file = (std::filesystem::path(dir) / "config.yaml").string();
  r.scene_file = r.summary.value("scene_file", "");
  if (r.scene_file.empty()) throw InputError(summary_file, "scene_file", "missing");
  r.checkpoint = loadCheckpoint(dir);
  return r;
}

void checkResumedRunIsUnchanged(const ResumableRun& r, const nlohmann::json& config_now, const std::string& world_now) {
  const nlohmann::json& config_then = r.summary.value("config", nlohmann::json());
  if (auto key = firstDifference(config_then, config_now)) {
    auto at = [&](const nlohmann::json& j) {
      const nlohmann::json::json_pointer ptr("/" + std::regex_replace(*key, std::regex("\\."), "/"));
      return j.contains(ptr) ? j.at(ptr).dump() : std::string("(absent)");
    };
    throw InputError(r.config_file, *key, "changed since the run started (was " + at(config_then) + ", now " +
                                              at(config_now) + "); --resume continues only the run as it began");
  }
  if (world_now.empty()) return;
  const std::string world_then = r.summary.value("world_sha256", "");
  if (world_then.empty())
    throw InputError((std::filesystem::path(r.dir) / "summary.json").string(), "world_sha256",
                     "missing: the run records no digest of its scene and robot, so its world cannot be checked");
  if (world_then != world_now)
    throw InputError(r.scene_file, "", "the scene or its robot changed since the run started (world_sha256 " +
                                          world_then.substr(0, 12) + "... then, " + world_now.substr(0, 12) +
                                          "... now); --resume continues only the run as it began");
}

}  // namespace nbv::io

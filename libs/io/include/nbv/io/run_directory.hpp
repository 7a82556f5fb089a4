#pragma once
// The rules of a run directory that every front end keeps alike (docs/RUN_OUTPUT.md): which run
// may be resumed, and that a resumed run is the run that began.

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "nbv/io/checkpoint.hpp"

namespace nbv::io {

/// The lock file of a run directory. It stays after the run (removing it would race with the
/// next claimant); the lock itself is what counts.
inline constexpr const char* kRunLockFile = "run.lock";

/// A run directory held by one run: an exclusive flock(2) on DIR/run.lock, which holds the
/// holder's pid. Held until destroyed; the kernel drops it when the process dies, so a killed run
/// leaves no stale lock. The descriptor is close-on-exec (a child process never inherits it).
class RunDirectoryLock {
 public:
  RunDirectoryLock() = default;
  ~RunDirectoryLock();
  RunDirectoryLock(RunDirectoryLock&& other) noexcept : fd_(other.fd_) { other.fd_ = -1; }
  RunDirectoryLock& operator=(RunDirectoryLock&& other) noexcept;
  RunDirectoryLock(const RunDirectoryLock&) = delete;
  RunDirectoryLock& operator=(const RunDirectoryLock&) = delete;
  bool held() const { return fd_ >= 0; }
  /// Takes the lock of `dir` (creating run.lock when `create`); false when no run.lock exists and
  /// !create. InputError naming the directory and the holder's pid when another holds it.
  bool acquire(const std::string& dir, bool create);

 private:
  int fd_ = -1;
};

/// Claims `dir` for a new run and returns its lock. The directory is this run's, and the run
/// writes it, when it does not exist (created), is empty, or holds only the start of a run that
/// left nothing to keep: no checkpoint/, and nothing but summary.json (0 iterations), config.yaml,
/// an empty iterations/, temporaries (*.tmp.*) and run.lock, as a run refused for bad input or
/// interrupted or killed during its set-up leaves (those entries are removed). Otherwise
/// InputError naming the directory and what it holds:
/// - another process runs in it (its run.lock is held): naming its pid, whatever `force` says;
/// - it holds a run directory (summary.json of format nbv-run/...) with more than that: refused,
///   unless `force`, which removes everything in it but run.lock;
/// - it holds anything else (not a run directory): refused even with `force`, which removes only
///   run directories.
/// IoError when the directory or its lock file cannot be created.
RunDirectoryLock claimNewRunDirectory(const std::string& dir, bool force);

/// Claims the run directory `dir` to resume it: InputError naming the directory and the holder's
/// pid when a process runs in it (a run is resumed only while nothing runs it).
RunDirectoryLock claimRunDirectoryToResume(const std::string& dir);

/// What an interrupted (or killed) run directory holds for `--resume`.
struct ResumableRun {
  std::string dir;
  std::string config_file;  ///< dir/config.yaml, the config the run wrote at its start
  std::string scene_file;   ///< summary.json's scene_file
  nlohmann::json summary;   ///< summary.json as the interrupted run left it
  Checkpoint checkpoint;
};

/// Reads `dir` for a resume. InputError naming the file and key when it is no run directory, the
/// run is not "running", "interrupted" or "io_error" (a finished or failed run does not resume),
/// or its checkpoint is missing or bad. Takes no lock (claimRunDirectoryToResume does).
ResumableRun openForResume(const std::string& dir);

/// Refuses (InputError naming config.yaml and the dotted key, or the scene file) a resume whose
/// effective config `config_now` (JSON, as RunMetadata::config) or world digest differs from what
/// the run recorded at its start. `world_now` empty: the front end has no world digest.
void checkResumedRunIsUnchanged(const ResumableRun& run, const nlohmann::json& config_now, const std::string& world_now);

/// The first key path (dotted, e.g. "sampling.n_candidates") at which two JSON values differ;
/// nullopt when they are equal.
std::optional<std::string> firstDifference(const nlohmann::json& a, const nlohmann::json& b, const std::string& at = "");

}  // namespace nbv::io

#pragma once
// The rules of a run directory that every front end keeps alike (docs/RUN_OUTPUT.md): which run
// may be resumed, and that a resumed run is the run that began.

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "nbv/io/checkpoint.hpp"

namespace nbv::io {

/// What an interrupted (or killed) run directory holds for `--resume`.
struct ResumableRun {
  std::string dir;
  std::string config_file;  ///< dir/config.yaml, the config the run wrote at its start
  std::string scene_file;   ///< summary.json's scene_file
  nlohmann::json summary;   ///< summary.json as the interrupted run left it
  Checkpoint checkpoint;
};

/// Reads `dir` for a resume. InputError naming the file and key when it is no run directory, the
/// run is not "running" or "interrupted" (a finished or failed run does not resume), or its
/// checkpoint is missing or bad.
ResumableRun openForResume(const std::string& dir);

/// Refuses (InputError naming config.yaml and the dotted key, or the scene file) a resume whose
/// effective config `config_now` (JSON, as RunMetadata::config) or world digest differs from what
/// the run recorded at its start. `world_now` empty: the front end has no world digest.
void checkResumedRunIsUnchanged(const ResumableRun& run, const nlohmann::json& config_now, const std::string& world_now);

/// The first key path (dotted, e.g. "sampling.n_candidates") at which two JSON values differ;
/// nullopt when they are equal.
std::optional<std::string> firstDifference(const nlohmann::json& a, const nlohmann::json& b, const std::string& at = "");

}  // namespace nbv::io

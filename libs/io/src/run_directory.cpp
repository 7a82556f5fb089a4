#include "nbv/io/run_directory.hpp"

#include <filesystem>
#include <fstream>
#include <regex>

#include "nbv/core/error.hpp"

namespace nbv::io {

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
  if (status != "running" && status != "interrupted")
    throw InputError(summary_file, "status", "the run is '" + status + "', only an interrupted or killed run resumes");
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

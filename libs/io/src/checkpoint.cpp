#include "nbv/io/checkpoint.hpp"

#include <cstdio>
#include <map>
#include <filesystem>
#include <fstream>

#include "json_values.hpp"
#include "nbv/core/error.hpp"
#include "nbv/io/run_writer.hpp"

namespace nbv::io {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kFormat = "nbv-checkpoint/1";

using detail::vec;

template <typename T>
T field(const json& j, const char* key, const std::string& file) {
  if (!j.contains(key)) throw InputError(file, key, "missing");
  try {
    return j.at(key).get<T>();
  } catch (const json::exception& e) {
    throw InputError(file, key, std::string("malformed: ") + e.what());
  }
}

VectorX toVector(const std::vector<double>& v) { return Eigen::Map<const VectorX>(v.data(), static_cast<Eigen::Index>(v.size())); }

}  // namespace

json toJson(const exploration::LoopState& s) {
  const auto& r = s.summary;
  json j;
  j["summary"] = {{"iterations", r.iterations},
                  {"views", r.views},
                  {"final_best_score", r.final_best_score},
                  {"pose_distance_m", r.pose_distance_m},
                  {"camera_path_m", r.camera_path_m},
                  {"joint_distance_rad", r.joint_distance_rad},
                  {"camera_rotation_rad", r.camera_rotation_rad},
                  {"planning_failures", r.planning_failures},
                  {"total_time_s", r.total_time_s}};
  j["inner_outer"] = {{"inner", s.inner_outer.inner},
                      {"outer", s.inner_outer.outer},
                      {"inner_m3", s.inner_outer.inner_m3},
                      {"outer_m3", s.inner_outer.outer_m3}};
  j["last_view_W"] = vec(s.last_view_W);
  j["revealed"] = s.revealed;
  j["outcomes"] = json::array();  // the calibrated stop's memory: [expected, expected and realised]
  for (const auto& [expected, realised] : s.outcomes) j["outcomes"].push_back({expected, realised});
  j["last_path"] = json::array();
  for (const VectorX& q : s.last_path) j["last_path"].push_back(vec(q));
  // Sorted by voxel so that the same state always gives the same file.
  std::map<std::uint32_t, json> misses;
  for (const auto& [voxel, dirs] : s.misses) {
    json d = json::array();
    for (const Vec3f& v : dirs) d.push_back({v.x(), v.y(), v.z()});
    misses[voxel] = d;
  }
  j["misses"] = json::array();
  for (const auto& [voxel, d] : misses) j["misses"].push_back({{"voxel", voxel}, {"directions", d}});
  j["consecutive_arm_faults"] = s.consecutive_arm_faults;
  return j;
}

exploration::LoopState loopStateFromJson(const json& j, const std::string& file) {
  exploration::LoopState s;
  const json sum = field<json>(j, "summary", file);
  auto& r = s.summary;
  r.iterations = field<int>(sum, "iterations", file);
  r.views = field<int>(sum, "views", file);
  r.final_best_score = field<double>(sum, "final_best_score", file);
  r.pose_distance_m = field<double>(sum, "pose_distance_m", file);
  r.camera_path_m = field<double>(sum, "camera_path_m", file);
  r.joint_distance_rad = field<double>(sum, "joint_distance_rad", file);
  r.camera_rotation_rad = field<double>(sum, "camera_rotation_rad", file);
  r.planning_failures = field<int>(sum, "planning_failures", file);
  r.total_time_s = field<double>(sum, "total_time_s", file);
  const json io = field<json>(j, "inner_outer", file);
  s.inner_outer.inner = field<std::size_t>(io, "inner", file);
  s.inner_outer.outer = field<std::size_t>(io, "outer", file);
  s.inner_outer.inner_m3 = field<double>(io, "inner_m3", file);
  s.inner_outer.outer_m3 = field<double>(io, "outer_m3", file);
  const auto view = field<std::vector<double>>(j, "last_view_W", file);
  if (view.size() != 3) throw InputError(file, "last_view_W", "expected [x, y, z]");
  s.last_view_W = Vec3(view[0], view[1], view[2]);
  s.revealed = field<std::vector<std::size_t>>(j, "revealed", file);
  // Absent in checkpoints written before the calibrated stop (stop.calibrated_views) existed.
  if (j.contains("outcomes"))
    for (const auto& o : field<std::vector<std::vector<std::size_t>>>(j, "outcomes", file)) {
      if (o.size() != 2) throw InputError(file, "outcomes", "expected [expected, realised]");
      s.outcomes.emplace_back(o[0], o[1]);
    }
  for (const auto& q : field<std::vector<std::vector<double>>>(j, "last_path", file)) s.last_path.push_back(toVector(q));
  for (const json& m : field<json>(j, "misses", file)) {
    auto& dirs = s.misses[field<std::uint32_t>(m, "voxel", file)];
    for (const auto& d : field<std::vector<std::vector<float>>>(m, "directions", file)) {
      if (d.size() != 3) throw InputError(file, "misses.directions", "expected [x, y, z]");
      dirs.emplace_back(d[0], d[1], d[2]);
    }
  }
  s.consecutive_arm_faults = field<int>(j, "consecutive_arm_faults", file);
  return s;
}

void saveCheckpoint(const std::string& run_dir, const exploration::LoopState& loop, const map::OccupancyMap& map,
                    const json& front_end, const json& writer) {
  const fs::path dir = fs::path(run_dir) / "checkpoint";
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError(dir.string(), "", "cannot create the checkpoint directory: " + ec.message());
  // The map goes to a file named by its iteration, then state.json (atomically) names it, then
  // the older maps go: whenever the process dies, state.json is the old or the new one, and the
  // map it names is complete.
  const std::string map_name = "map_" + std::to_string(loop.summary.iterations) + ".ot";
  const fs::path map_tmp = dir / ("map_" + std::to_string(loop.summary.iterations) + ".tmp.ot");  // save wants .ot
  map.save(map_tmp.string());
  fs::rename(map_tmp, dir / map_name, ec);
  if (ec) throw InputError((dir / map_name).string(), "", "cannot write the checkpoint map: " + ec.message());
  const json j = {{"format", kFormat}, {"map", map_name}, {"loop", toJson(loop)}, {"front_end", front_end},
                  {"writer", writer}};
  writeJsonFile((dir / "state.json").string(), j);
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name != map_name && name.rfind("map_", 0) == 0) fs::remove(e.path(), ec);
  }
}

Checkpoint loadCheckpoint(const std::string& run_dir) {
  const fs::path dir = fs::path(run_dir) / "checkpoint";
  const std::string file = (dir / "state.json").string();
  std::ifstream in(file);
  if (!in) throw InputError(file, "", "no checkpoint to resume from (the run stopped before its first iteration ended?)");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    throw InputError(file, "", std::string("not valid JSON: ") + e.what());
  }
  if (field<std::string>(j, "format", file) != kFormat) throw InputError(file, "format", "expected " + std::string(kFormat));
  Checkpoint c;
  c.loop = loopStateFromJson(field<json>(j, "loop", file), file);
  c.front_end = field<json>(j, "front_end", file);
  c.writer = field<json>(j, "writer", file);
  const std::string map_name = field<std::string>(j, "map", file);
  if (map_name.find('/') != std::string::npos) throw InputError(file, "map", "must be a file name in checkpoint/");
  c.map_file = (dir / map_name).string();
  if (!fs::exists(c.map_file)) throw InputError(file, "map", "names " + c.map_file + ", which does not exist");
  return c;
}

}  // namespace nbv::io

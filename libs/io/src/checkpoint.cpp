#include "nbv/io/checkpoint.hpp"

#include <cstdio>
#include <map>
#include <filesystem>
#include <fstream>

#include "record_json.hpp"
#include "nbv/core/error.hpp"
#include "nbv/io/run_writer.hpp"

namespace nbv::io {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kFormat = "nbv-checkpoint/1";

template <typename T>
T field(const json& j, const char* key, const std::string& file) {
  if (!j.contains(key)) throw InputError(file, key, "missing");
  try {
    return j.at(key).get<T>();
  } catch (const json::exception& e) {
    throw InputError(file, key, std::string("malformed: ") + e.what());
  }
}

}  // namespace

json toJson(const exploration::LoopState& s) {
  json j = json::object();
  detail::JsonWriter w(j, exploration::kLoopCheckpoint);
  exploration::declare(w, s);
  return j;
}

exploration::LoopState loopStateFromJson(const json& j, const std::string& file) {
  exploration::LoopState s;
  detail::JsonReader r(j, exploration::kLoopCheckpoint, file);
  exploration::declare(r, s);
  return s;
}

void saveCheckpoint(const std::string& run_dir, const exploration::LoopState& loop, const map::OccupancyMap& map,
                    const json& front_end, const json& writer) {
  const fs::path dir = fs::path(run_dir) / "checkpoint";
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw IoError(dir.string(), "cannot create the checkpoint directory", ec.value());
  // The map goes to a file named by its iteration (atomically), then state.json (atomically)
  // names it, then the older maps go: whenever the process dies or a write fails, state.json is
  // the old or the new one, and the map it names is complete.
  const std::string map_name = "map_" + std::to_string(loop.summary.iterations) + ".ot";
  map.save((dir / map_name).string());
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

// io::loadCheckpoint and io::loadCheckpointMap on an arbitrary checkpoint/: parts split at lines
// "=====": state.json, then the files it may name. nbv-checkpoint/2: part k is written under the
// k-th name of state.json's "chain" (the binary files, full snapshot then deltas) when state.json
// parses and names one, else as part_<k>.nbvc. nbv-checkpoint/1: part 1 is also written as
// checkpoint/map_<n>.ot for every n the state could name, so a mutated iteration count still finds
// a map. Then the map is loaded as --resume does. Seeds: the checkpoints of a short run at 0.1 m
// (tests/fuzz/data), v1 with its .ot, v2 with its chain of a full snapshot and two deltas, each
// also whole, without their files, and with another map file.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "fuzz_util.hpp"
#include "nbv/core/error.hpp"
#include "nbv/io/checkpoint.hpp"
#include "nbv/map/occupancy_map.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fs = std::filesystem;
  const std::string in(reinterpret_cast<const char*>(data), size);
  const std::string sep = "\n=====\n";
  std::vector<std::string> parts;
  for (std::size_t at = 0;;) {
    const std::size_t cut = in.find(sep, at);
    parts.push_back(in.substr(at, cut == std::string::npos ? std::string::npos : cut - at));
    if (cut == std::string::npos) break;
    at = cut + sep.size();
  }
  const fs::path run = nbv::fuzz::workDir("checkpoint") / "run", dir = run / "checkpoint";
  fs::remove_all(run);
  fs::create_directories(dir);
  auto write = [](const fs::path& p, const std::string& bytes) {
    nbv::fuzz::writeFile(p, reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
  };
  write(dir / "state.json", parts[0]);
  std::vector<std::string> names;
  const nlohmann::json state = nlohmann::json::parse(parts[0], nullptr, false);
  if (state.is_object() && state.contains("chain") && state["chain"].is_array())
    for (const auto& n : state["chain"])
      if (n.is_string()) names.push_back(n.get<std::string>());
  for (std::size_t k = 1; k < parts.size(); ++k) {
    const std::string& name = k - 1 < names.size() ? names[k - 1] : "";
    const bool plain = !name.empty() && name.find('/') == std::string::npos && name != "." && name != "..";
    write(dir / (plain ? name : "part_" + std::to_string(k) + ".nbvc"), parts[k]);
  }
  if (parts.size() > 1)
    for (const char* name : {"map_0.ot", "map_1.ot", "map_2.ot", "map_3.ot"}) write(dir / name, parts[1]);
  try {
    const nbv::io::Checkpoint c = nbv::io::loadCheckpoint(run.string());
    nbv::map::MapConfig config;
    config.resolution_m = 0.1;  // the seed run's (tests/fuzz/data/checkpoint_state.json)
    config.threads = 1;
    const nbv::Aabb volume{nbv::Vec3(0.7, -0.4, 0.4), nbv::Vec3(1.3, 0.4, 0.9)};  // tests/data/scene_small.yaml
    (void)nbv::io::loadCheckpointMap(c, config, volume)->stats();
  } catch (const nbv::InputError& e) {
    nbv::fuzz::rejected(e);
  }
  return 0;
}

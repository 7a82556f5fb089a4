// io::loadCheckpoint on an arbitrary checkpoint/: parts split at lines "=====": state.json, then
// the map file it may name (written as checkpoint/map_<n>.ot for every n the state could name,
// so a mutated iteration count still finds a map); then the map it names is loaded as --resume
// does (map::loadOccupancyMap). Seeds: the checkpoint of a short run at 0.1 m (tests/fuzz/data),
// whole, without its map, and with another map file.
#include <string>

#include "fuzz_util.hpp"
#include "nbv/core/error.hpp"
#include "nbv/io/checkpoint.hpp"
#include "nbv/map/occupancy_map.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fs = std::filesystem;
  const std::string in(reinterpret_cast<const char*>(data), size);
  const std::string sep = "\n=====\n";
  const std::size_t cut = in.find(sep);
  const std::string state = in.substr(0, cut), map_bytes = cut == std::string::npos ? "" : in.substr(cut + sep.size());
  const fs::path run = nbv::fuzz::workDir("checkpoint") / "run", dir = run / "checkpoint";
  fs::remove_all(run);
  fs::create_directories(dir);
  nbv::fuzz::writeFile(dir / "state.json", reinterpret_cast<const std::uint8_t*>(state.data()), state.size());
  if (cut != std::string::npos)
    for (const char* name : {"map_0.ot", "map_1.ot", "map_2.ot", "map_3.ot"})
      nbv::fuzz::writeFile(dir / name, reinterpret_cast<const std::uint8_t*>(map_bytes.data()), map_bytes.size());
  try {
    const nbv::io::Checkpoint c = nbv::io::loadCheckpoint(run.string());
    nbv::map::MapConfig config;
    config.resolution_m = 0.1;  // the seed run's (tests/fuzz/data/checkpoint_state.json)
    config.threads = 1;
    const nbv::Aabb volume{nbv::Vec3(0.7, -0.4, 0.4), nbv::Vec3(1.3, 0.4, 0.9)};  // tests/data/scene_small.yaml
    (void)nbv::map::loadOccupancyMap(c.map_file, config, volume)->stats();
  } catch (const nbv::InputError& e) {
    nbv::fuzz::rejected(e);
  }
  return 0;
}

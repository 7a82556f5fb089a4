// map::loadOccupancyMap on an arbitrary .bt or .ot file: the pre-validator, then OctoMap's reader,
// then the copy into either backend. Byte 0 picks extension, backend and resolution (a file whose
// resolution differs from the config's is rejected early, so several are tried); the rest is the
// file. Seeds carry that byte in front of real map files.
#include "fuzz_util.hpp"
#include "nbv/core/error.hpp"
#include "nbv/map/occupancy_map.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const double kResolutions[4] = {0.04, 0.02, 0.05, 0.1};
  const std::uint8_t mode = data[0];
  const auto file = nbv::fuzz::workDir("octree_file") / ((mode & 1) ? "input.ot" : "input.bt");
  nbv::fuzz::writeFile(file, data + 1, size - 1);
  nbv::map::MapConfig config;
  config.backend = (mode & 2) ? "octomap" : "fast";
  config.resolution_m = kResolutions[(mode >> 2) & 3];
  config.threads = 1;
  // A small volume keeps the copy cheap; the file may hold nodes anywhere.
  const nbv::Aabb volume{nbv::Vec3(-0.2, -0.2, 0.0), nbv::Vec3(0.2, 0.2, 0.4)};
  try {
    auto map = nbv::map::loadOccupancyMap(file.string(), config, volume);
    (void)map->stats();
  } catch (const nbv::InputError& e) {
    nbv::fuzz::rejected(e);
  }
  return 0;
}

// A voxel set, and a map, as an OctoMap binary stream (occupancy_map.hpp: writeOctreeBinary;
// octomap_binary.hpp).
#include <octomap/OcTree.h>

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "nbv/core/error.hpp"
#include "nbv/map/occupancy_map.hpp"
#include "nbv/map/octomap_binary.hpp"

namespace nbv::map {

void writeOctreeBinary(std::ostream& out, const VoxelGrid& grid, const std::vector<std::uint8_t>& occupied) {
  if (occupied.size() != grid.count())
    throw std::invalid_argument("writeOctreeBinary: " + std::to_string(occupied.size()) + " flags for a grid of " +
                                std::to_string(grid.count()) + " voxels");
  octomap::OcTree tree(grid.resolution_m);
  // Every node at the clamping maximum: far above any occupancy threshold a reader applies.
  const float occupied_log_odds = tree.getClampingThresMaxLog();
  for (std::size_t i = 0; i < occupied.size(); ++i) {
    if (!occupied[i]) continue;
    const Vec3 c = grid.center(grid.fromLinear(i));
    octomap::OcTreeKey key;
    if (!tree.coordToKeyChecked(c.x(), c.y(), c.z(), key))
      throw std::invalid_argument("writeOctreeBinary: voxel centre outside OctoMap's key range");
    tree.setNodeValue(key, occupied_log_odds, true);
  }
  // No updateInnerOccupancy(): the stream holds the structure and the leaves only, and a reader
  // derives inner nodes from their children.
  tree.prune();
  // The header prints the resolution with the stream's precision: all digits, so a reader gets
  // exactly this grid's voxel size back.
  const std::streamsize precision = out.precision(17);
  tree.writeBinaryConst(out);
  out.precision(precision);
  if (!out) throw std::runtime_error("writeOctreeBinary: write failed");
}

OctomapBinary octomapBinary(const OccupancyMap& map) {
  // The map writes OctoMap's own .bt (its backends keep OctoMap types private); OctoMap reads it
  // back and serialises the tree as octomap_msgs::binaryMapToMsg does (writeBinaryData).
  static std::atomic<unsigned> counter{0};
  const std::filesystem::path tmp = std::filesystem::temp_directory_path() /
                                    ("nbv_map_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + ".bt");
  map.save(tmp.string());
  octomap::OcTree tree(map.resolution());
  const bool read = tree.readBinary(tmp.string());
  std::error_code ec;
  std::filesystem::remove(tmp, ec);
  if (!read) throw RunError("OctoMap could not read back the map written to " + tmp.string());
  std::stringstream data;
  if (!tree.writeBinaryData(data)) throw RunError("OctoMap could not serialise the map");
  const std::string bytes = data.str();
  return {tree.getTreeType(), tree.getResolution(), std::vector<std::uint8_t>(bytes.begin(), bytes.end())};
}

}  // namespace nbv::map

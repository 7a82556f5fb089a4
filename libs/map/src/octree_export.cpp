// A voxel set as an OctoMap binary stream (occupancy_map.hpp: writeOctreeBinary).
#include <octomap/OcTree.h>

#include <ostream>
#include <stdexcept>
#include <string>

#include "nbv/map/occupancy_map.hpp"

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

}  // namespace nbv::map

#pragma once
// Our voxel index <-> OctoMap's key, through OctoMap's key API rather than its tree_max_val
// written out: voxel 0's key is OcTree::coordToKey of voxel 0's centre, and an index maps to a
// key by that offset (VoxelGrid::indexOf floors coord * (1 / res) exactly as coordToKey does).
// Private to the map module, which is OctoMap's one seam.

#include <octomap/OcTree.h>

#include "nbv/map/voxel_grid.hpp"

namespace nbv::map::detail {

/// OctoMap's key of voxel index 0 in `tree` (tree_max_val for every tree of depth 16).
inline int keyOffset(const octomap::OcTree& tree) {
  return static_cast<int>(tree.coordToKey(0.5 * tree.getResolution()));
}

inline octomap::OcTreeKey toKey(const VoxelIndex& i, int offset) {
  return octomap::OcTreeKey(static_cast<octomap::key_type>(i.x() + offset), static_cast<octomap::key_type>(i.y() + offset),
                            static_cast<octomap::key_type>(i.z() + offset));
}

inline VoxelIndex toIndex(const octomap::OcTreeKey& k, int offset) {
  return VoxelIndex(static_cast<int>(k[0]) - offset, static_cast<int>(k[1]) - offset, static_cast<int>(k[2]) - offset);
}

}  // namespace nbv::map::detail

#pragma once
// Unknown-space analysis of the paper's sections 3.2 (clusters) and 3.6 (inner/outer volume).

#include <vector>

#include "nbv/map/occupancy_map.hpp"

namespace nbv::map {

/// A spatially connected group of unknown voxels (paper 3.2, Fig. 4).
struct Cluster {
  std::vector<VoxelIndex> voxels;
  Vec3 centroid_W = Vec3::Zero();  ///< mean of the voxel centres
  double volume_m3 = 0;
  std::size_t size() const { return voxels.size(); }
};

/// Flood fill over voxel centres: two unknown voxels are neighbours when their centres are at most
/// `neighbour_factor` * resolution apart (paper: "just over the double of the resolution", 2.05).
/// Clusters are sorted by size, largest first, ties by smallest linear index, so the order is
/// deterministic.
std::vector<Cluster> clusterUnknown(const std::vector<VoxelIndex>& unknown, const VoxelGrid& grid,
                                    double neighbour_factor = 2.05);

/// Inner and outer unknown volume for the denominator of Eq. 2 (paper 3.6): an unknown voxel of
/// the exploration volume whose six face neighbours are all unknown is inner, otherwise outer.
struct InnerOuterVolume {
  std::size_t inner = 0, outer = 0;
  double inner_m3 = 0, outer_m3 = 0;
};

InnerOuterVolume computeInnerOuter(const OccupancyMap& map);

}  // namespace nbv::map

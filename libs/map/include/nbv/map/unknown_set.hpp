#pragma once
// The unknown voxels of the exploration volume at one moment (issue 23): one snapshot per
// iteration, built once from the map and read by clustering (map::clusterUnknown), sampling
// (views::sampleViews, the plausibility test) and evaluation (evaluation::EvaluationContext, paper
// 3.5: "after computing the central point of all unknown voxels"), instead of each rebuilding it.

#include <cstdint>
#include <vector>

#include "nbv/core/types.hpp"
#include "nbv/map/occupancy_map.hpp"

namespace nbv::map {

/// Parallel lists, in the exploration grid's linear order (ascending). Valid while the map is not
/// integrated into; it holds no reference to it.
struct UnknownSet {
  std::vector<VoxelIndex> voxels;     ///< as OccupancyMap::unknownVoxels()
  std::vector<std::uint64_t> linear;  ///< their exploration-grid linear indices
  std::vector<Vec3> centres;          ///< their centres, world frame

  std::size_t size() const { return voxels.size(); }
  bool empty() const { return voxels.empty(); }

  /// @return the unknown voxels of `map`'s exploration volume now.
  static UnknownSet of(const OccupancyMap& map) {
    UnknownSet s;
    map.unknownVoxels(s.voxels);
    const VoxelGrid& g = map.explorationGrid();
    s.linear.reserve(s.voxels.size());
    s.centres.reserve(s.voxels.size());
    for (const VoxelIndex& v : s.voxels) {
      s.linear.push_back(static_cast<std::uint64_t>(g.linear(v)));
      s.centres.push_back(g.center(v));
    }
    return s;
  }
};

}  // namespace nbv::map

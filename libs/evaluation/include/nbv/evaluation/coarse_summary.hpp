#pragma once
// The coarse summary of an occupancy map the coarse-to-fine evaluation ranks candidates on
// (EvaluationConfig::coarse_factor, EvaluationContext::coarsened): per coarse cell of factor^3
// voxels, how many of its voxels are occupied, unknown inside the exploration volume and unknown
// outside it, kept up to date from the tiles the map reports changed.

#include <cstdint>
#include <vector>

#include "nbv/map/occupancy_map.hpp"

namespace nbv::evaluation {

/// The factor-f cell holding voxel v: floor(v / f) per axis.
map::VoxelIndex coarseCell(const map::VoxelIndex& v, int factor);

/// The grid of factor-f cells, aligned to multiples of f on the world grid, covering every voxel
/// of `g` (resolution f x g's).
map::VoxelGrid coarsenGrid(const map::VoxelGrid& g, int factor);

/// Counts per coarse cell of a map's filter grid coarsened by `factor` (coarsenGrid). update()
/// reads only the tiles changed since the last one (OccupancyMap::tiles) and keeps one byte per
/// filter voxel, its last state, to apply what changed as differences. Thread safety: update()
/// must not overlap any other call.
class CoarseSummary {
 public:
  struct Cell {
    std::uint16_t occupied = 0;
    std::uint16_t unknown_inside = 0;   ///< unknown voxels of the exploration grid
    std::uint16_t unknown_outside = 0;  ///< unknown voxels of the filter grid outside it
  };

  /// Every voxel of `map`'s grids unknown; call update(map) before reading. InputError unless
  /// 1 < factor <= 16.
  CoarseSummary(const map::OccupancyMap& map, int factor);

  /// Brings the counts to `map`'s current states. Another map object than the last update's, or
  /// one whose changeCount() went back, is read whole; so is every update of a map that does not
  /// track changes (OccupancyMap::tracksChanges). std::logic_error when its grids are not the ones
  /// the summary was built for.
  void update(const map::OccupancyMap& map);

  int factor() const { return factor_; }
  const map::VoxelGrid& filterGrid() const { return coarse_filter_; }           ///< the coarse cells
  const map::VoxelGrid& explorationGrid() const { return coarse_exploration_; }  ///< those over the exploration grid
  /// The cell at a coarse index of filterGrid() (all zero outside it).
  Cell cell(const map::VoxelIndex& coarse) const {
    return coarse_filter_.contains(coarse) ? cells_[coarse_filter_.linear(coarse)] : Cell{};
  }
  const std::vector<Cell>& cells() const { return cells_; }  ///< in filterGrid()'s linear order
  /// The state update() last read of a voxel of the map's filter grid (Unknown outside it).
  map::VoxelState fineState(const map::VoxelIndex& v) const;

 private:
  void reset();
  void apply(const map::VoxelIndex& fine_local, map::VoxelState now);

  int factor_;
  map::VoxelGrid filter_, exploration_, coarse_filter_, coarse_exploration_;
  std::vector<std::uint8_t> fine_;  // map::VoxelState per filter voxel, filter_'s linear order
  std::vector<Cell> cells_;
  const map::OccupancyMap* source_ = nullptr;
  std::uint64_t seen_ = 0;  // source_->changeCount() at the last update
};

}  // namespace nbv::evaluation

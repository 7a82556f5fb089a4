#include "nbv/evaluation/coarse_summary.hpp"

#include <stdexcept>
#include <string>

#include "nbv/core/error.hpp"

namespace nbv::evaluation {

using map::VoxelIndex;
using map::VoxelState;

namespace {
int floorDiv(int a, int f) { return a >= 0 ? a / f : -((-a + f - 1) / f); }
bool sameGrid(const map::VoxelGrid& a, const map::VoxelGrid& b) {
  return a.min_index == b.min_index && a.dims == b.dims && a.resolution_m == b.resolution_m;
}
}  // namespace

VoxelIndex coarseCell(const VoxelIndex& v, int f) { return VoxelIndex(floorDiv(v.x(), f), floorDiv(v.y(), f), floorDiv(v.z(), f)); }

map::VoxelGrid coarsenGrid(const map::VoxelGrid& g, int f) {
  map::VoxelGrid c;
  c.resolution_m = g.resolution_m * f;
  c.min_index = coarseCell(g.min_index, f);
  c.dims = coarseCell(g.min_index + g.dims - VoxelIndex::Ones(), f) + VoxelIndex::Ones() - c.min_index;
  return c;
}

CoarseSummary::CoarseSummary(const map::OccupancyMap& map, int factor)
    : factor_(factor), filter_(map.filterGrid()), exploration_(map.explorationGrid()) {
  // 16^3 voxels per cell still fit the 16-bit counts.
  if (factor < 2 || factor > 16)
    throw InputError("", "evaluation.coarse_factor", "a coarse summary needs 2 to 16, got " + std::to_string(factor));
  coarse_filter_ = coarsenGrid(filter_, factor);
  coarse_exploration_ = coarsenGrid(exploration_, factor);
  reset();
}

void CoarseSummary::reset() {
  fine_.assign(filter_.count(), static_cast<std::uint8_t>(VoxelState::Unknown));
  cells_.assign(coarse_filter_.count(), Cell{});
  for (int z = 0; z < filter_.dims.z(); ++z)
    for (int y = 0; y < filter_.dims.y(); ++y)
      for (int x = 0; x < filter_.dims.x(); ++x) {
        const VoxelIndex v = filter_.min_index + VoxelIndex(x, y, z);
        Cell& c = cells_[coarse_filter_.linear(coarseCell(v, factor_))];
        ++(exploration_.contains(v) ? c.unknown_inside : c.unknown_outside);
      }
  source_ = nullptr;
  seen_ = 0;
}

void CoarseSummary::apply(const VoxelIndex& local, VoxelState now) {
  std::uint8_t& was = fine_[filter_.linear(filter_.min_index + local)];
  if (was == static_cast<std::uint8_t>(now)) return;
  const VoxelIndex v = filter_.min_index + local;
  Cell& c = cells_[coarse_filter_.linear(coarseCell(v, factor_))];
  const bool inside = exploration_.contains(v);
  auto count = [&](VoxelState s, int d) {
    if (s == VoxelState::Occupied) c.occupied = static_cast<std::uint16_t>(c.occupied + d);
    if (s == VoxelState::Unknown) {
      std::uint16_t& u = inside ? c.unknown_inside : c.unknown_outside;
      u = static_cast<std::uint16_t>(u + d);
    }
  };
  count(static_cast<VoxelState>(was), -1);
  count(now, +1);
  was = static_cast<std::uint8_t>(now);
}

void CoarseSummary::update(const map::OccupancyMap& map) {
  if (!sameGrid(map.filterGrid(), filter_) || !sameGrid(map.explorationGrid(), exploration_))
    throw std::logic_error("CoarseSummary::update: a map with other grids than the summary's");
  const bool incremental = map.tracksChanges() && source_ == &map && map.changeCount() >= seen_;
  if (!incremental && source_) reset();
  const std::uint64_t since = incremental ? seen_ : 0;
  const VoxelIndex td = map.tileDims();
  VoxelState states[map::OccupancyMap::kTileVoxels];
  map.tiles(since, [&](std::uint32_t t, const float* lo) {
    map.statesOfLogOdds(lo, map::OccupancyMap::kTileVoxels, states);
    const VoxelIndex corner = map::OccupancyMap::kTileSide *
                              VoxelIndex(static_cast<int>(t % td.x()), static_cast<int>((t / td.x()) % td.y()),
                                         static_cast<int>(t / (static_cast<std::uint32_t>(td.x()) * td.y())));
    for (std::size_t o = 0; o < map::OccupancyMap::kTileVoxels; ++o) {
      const VoxelIndex local = corner + VoxelIndex(static_cast<int>(o & 7), static_cast<int>((o >> 3) & 7), static_cast<int>(o >> 6));
      if ((local.array() >= filter_.dims.array()).any()) continue;
      apply(local, states[o]);
    }
  });
  source_ = &map;
  seen_ = map.changeCount();
}

VoxelState CoarseSummary::fineState(const VoxelIndex& v) const {
  return filter_.contains(v) ? static_cast<VoxelState>(fine_[filter_.linear(v)]) : VoxelState::Unknown;
}

}  // namespace nbv::evaluation

#include "nbv/map/clusters.hpp"

#include <algorithm>
#include <cmath>

#include "nbv/core/error.hpp"

namespace nbv::map {

std::vector<Cluster> clusterUnknown(const std::vector<VoxelIndex>& unknown, const VoxelGrid& grid,
                                    double neighbour_factor) {
  if (!std::isfinite(neighbour_factor) || neighbour_factor < 1.0 || neighbour_factor > 8.0)
    throw InputError("", "neighbour_factor", "must be in [1, 8], got " + std::to_string(neighbour_factor));
  // Neighbour offsets: every integer offset whose centre distance is within the factor.
  const int r = static_cast<int>(std::floor(neighbour_factor));
  const double r2 = neighbour_factor * neighbour_factor;
  std::vector<VoxelIndex> offsets;
  for (int z = -r; z <= r; ++z)
    for (int y = -r; y <= r; ++y)
      for (int x = -r; x <= r; ++x) {
        const int d2 = x * x + y * y + z * z;
        if (d2 > 0 && d2 <= r2) offsets.emplace_back(x, y, z);
      }

  // Dense label grid: -1 not unknown, 0 unknown and unvisited, k > 0 cluster k.
  std::vector<std::int32_t> label(grid.count(), -1);
  std::vector<std::size_t> seeds;
  seeds.reserve(unknown.size());
  for (const VoxelIndex& v : unknown) {
    if (!grid.contains(v)) continue;
    const std::size_t i = grid.linear(v);
    if (label[i] == -1) {
      label[i] = 0;
      seeds.push_back(i);
    }
  }
  std::sort(seeds.begin(), seeds.end());

  std::vector<Cluster> clusters;
  std::vector<std::size_t> queue;
  const double vol = grid.voxelVolume();
  for (std::size_t s : seeds) {
    if (label[s] != 0) continue;
    const std::int32_t id = static_cast<std::int32_t>(clusters.size()) + 1;
    Cluster c;
    queue.clear();
    queue.push_back(s);
    label[s] = id;
    Vec3 sum = Vec3::Zero();
    for (std::size_t q = 0; q < queue.size(); ++q) {
      const VoxelIndex v = grid.fromLinear(queue[q]);
      c.voxels.push_back(v);
      sum += grid.center(v);
      for (const VoxelIndex& o : offsets) {
        const VoxelIndex n = v + o;
        if (!grid.contains(n)) continue;
        const std::size_t ni = grid.linear(n);
        if (label[ni] == 0) {
          label[ni] = id;
          queue.push_back(ni);
        }
      }
    }
    c.centroid_W = sum / static_cast<double>(c.voxels.size());
    c.volume_m3 = static_cast<double>(c.voxels.size()) * vol;
    clusters.push_back(std::move(c));
  }
  // Seeds were visited in increasing linear order, so a stable sort by size keeps ties ordered by
  // their smallest linear index.
  std::stable_sort(clusters.begin(), clusters.end(),
                   [](const Cluster& a, const Cluster& b) { return a.size() > b.size(); });
  return clusters;
}

InnerOuterVolume computeInnerOuter(const OccupancyMap& map) {
  const VoxelGrid& g = map.explorationGrid();
  const auto& st = map.explorationStates();
  InnerOuterVolume r;
  const std::size_t dx = static_cast<std::size_t>(g.dims.x()), dxy = dx * static_cast<std::size_t>(g.dims.y());
  const std::size_t step[3] = {1, dx, dxy};
  for (std::size_t i = 0; i < st.size(); ++i) {
    if (st[i] != VoxelState::Unknown) continue;
    const VoxelIndex v = g.fromLinear(i);
    const VoxelIndex rel = v - g.min_index;
    bool inner = true;
    for (int a = 0; a < 3 && inner; ++a) {
      for (int sgn = -1; sgn <= 1 && inner; sgn += 2) {
        const int c = rel[a] + sgn;
        VoxelState ns;
        if (c >= 0 && c < g.dims[a]) {
          ns = st[sgn > 0 ? i + step[a] : i - step[a]];
        } else {
          VoxelIndex n = v;
          n[a] += sgn;
          ns = map.state(n);  // beyond the exploration grid: the filter volume's state
        }
        if (ns != VoxelState::Unknown) inner = false;
      }
    }
    (inner ? r.inner : r.outer)++;
  }
  const double vol = g.voxelVolume();
  r.inner_m3 = double(r.inner) * vol;
  r.outer_m3 = double(r.outer) * vol;
  return r;
}

}  // namespace nbv::map

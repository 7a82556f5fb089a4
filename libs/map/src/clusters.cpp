#include "nbv/map/clusters.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "nbv/core/error.hpp"

namespace nbv::map {

namespace {

/// Union-find over runs; the smaller index becomes the root, so roots are first runs in scan order.
struct Dsu {
  std::vector<std::uint32_t> parent;
  std::uint32_t find(std::uint32_t a) {
    while (parent[a] != a) {
      parent[a] = parent[parent[a]];
      a = parent[a];
    }
    return a;
  }
  void unite(std::uint32_t a, std::uint32_t b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (a < b) parent[b] = a;
    else parent[a] = b;
  }
};

struct Run {
  int x0, x1;  // inclusive, grid-relative
};

}  // namespace

// Run-based connected components: unknown voxels are grouped into runs along x (a run is
// connected by construction), then runs are joined with runs in the neighbouring rows that come
// within the neighbour distance. Equivalent to the paper's flood fill over voxel centres (3.2), at
// a cost per run instead of per voxel and neighbour.
std::vector<Cluster> clusterUnknown(const std::vector<VoxelIndex>& unknown, const VoxelGrid& grid,
                                    double neighbour_factor) {
  if (!std::isfinite(neighbour_factor) || neighbour_factor < 1.0 || neighbour_factor > 8.0)
    throw InputError("", "neighbour_factor", "must be in [1, 8], got " + std::to_string(neighbour_factor));
  const int r = static_cast<int>(std::floor(neighbour_factor));
  const double f2 = neighbour_factor * neighbour_factor;
  // Row offsets (dy, dz) of the half neighbourhood that precedes a row in scan order, with the
  // largest |dx| still within the factor.
  struct RowOffset { int dy, dz, max_dx; };
  std::vector<RowOffset> row_offsets;
  for (int dz = -r; dz <= 0; ++dz)
    for (int dy = -r; dy <= r; ++dy) {
      if (dz == 0 && dy >= 0) continue;
      const int d2 = dy * dy + dz * dz;
      if (d2 > f2) continue;
      row_offsets.push_back({dy, dz, static_cast<int>(std::floor(std::sqrt(f2 - d2) + 1e-12))});
    }
  const int same_row_gap = static_cast<int>(std::floor(neighbour_factor + 1e-12));  // centre distance along x

  const int dx = grid.dims.x(), dy = grid.dims.y(), dz = grid.dims.z();
  std::vector<std::uint8_t> flag(grid.count(), 0);
  for (const VoxelIndex& v : unknown)
    if (grid.contains(v)) flag[grid.linear(v)] = 1;

  std::vector<Run> runs;
  const std::size_t rows = static_cast<std::size_t>(dy) * static_cast<std::size_t>(dz);
  std::vector<std::uint32_t> row_start(rows + 1, 0);
  for (std::size_t row = 0; row < rows; ++row) {
    row_start[row] = static_cast<std::uint32_t>(runs.size());
    const std::uint8_t* f = flag.data() + row * static_cast<std::size_t>(dx);
    for (int x = 0; x < dx;) {
      if (!f[x]) {
        ++x;
        continue;
      }
      const int x0 = x;
      while (x < dx && f[x]) ++x;
      runs.push_back({x0, x - 1});
    }
  }
  row_start[rows] = static_cast<std::uint32_t>(runs.size());

  Dsu dsu;
  dsu.parent.resize(runs.size());
  for (std::uint32_t i = 0; i < runs.size(); ++i) dsu.parent[i] = i;
  for (int z = 0; z < dz; ++z)
    for (int y = 0; y < dy; ++y) {
      const std::size_t row = static_cast<std::size_t>(y) + static_cast<std::size_t>(dy) * static_cast<std::size_t>(z);
      const std::uint32_t rb = row_start[row], re = row_start[row + 1];
      if (rb == re) continue;
      for (std::uint32_t i = rb + 1; i < re; ++i)
        if (runs[i].x0 - runs[i - 1].x1 <= same_row_gap) dsu.unite(i - 1, i);
      for (const RowOffset& o : row_offsets) {
        const int ny = y + o.dy, nz = z + o.dz;
        if (ny < 0 || ny >= dy || nz < 0) continue;
        const std::size_t nrow = static_cast<std::size_t>(ny) + static_cast<std::size_t>(dy) * static_cast<std::size_t>(nz);
        std::uint32_t j = row_start[nrow];
        const std::uint32_t je = row_start[nrow + 1];
        for (std::uint32_t i = rb; i < re && j < je; ++i) {
          while (j < je && runs[j].x1 < runs[i].x0 - o.max_dx) ++j;
          for (std::uint32_t k = j; k < je && runs[k].x0 <= runs[i].x1 + o.max_dx; ++k) dsu.unite(i, k);
        }
      }
    }

  // Clusters numbered by their first run in scan order (= smallest linear index). Two passes:
  // sizes first, so every voxel list is allocated once at its final size.
  std::vector<std::int32_t> cluster_of_root(runs.size(), -1);
  std::vector<std::uint32_t> run_cluster(runs.size());
  struct Sum { std::int64_t x = 0, y = 0, z = 0, n = 0; };
  std::vector<Sum> sums;
  for (int z = 0; z < dz; ++z)
    for (int y = 0; y < dy; ++y) {
      const std::size_t row = static_cast<std::size_t>(y) + static_cast<std::size_t>(dy) * static_cast<std::size_t>(z);
      for (std::uint32_t i = row_start[row]; i < row_start[row + 1]; ++i) {
        const std::uint32_t root = dsu.find(i);
        if (cluster_of_root[root] < 0) {
          cluster_of_root[root] = static_cast<std::int32_t>(sums.size());
          sums.emplace_back();
        }
        const auto c = static_cast<std::uint32_t>(cluster_of_root[root]);
        run_cluster[i] = c;
        const Run& run = runs[i];
        const std::int64_t n = run.x1 - run.x0 + 1;
        Sum& s = sums[c];
        s.x += (std::int64_t(run.x0) + run.x1) * n / 2;
        s.y += std::int64_t(y) * n;
        s.z += std::int64_t(z) * n;
        s.n += n;
      }
    }
  std::vector<Cluster> clusters(sums.size());
  for (std::size_t c = 0; c < sums.size(); ++c) clusters[c].voxels.reserve(static_cast<std::size_t>(sums[c].n));
  for (int z = 0; z < dz; ++z)
    for (int y = 0; y < dy; ++y) {
      const std::size_t row = static_cast<std::size_t>(y) + static_cast<std::size_t>(dy) * static_cast<std::size_t>(z);
      for (std::uint32_t i = row_start[row]; i < row_start[row + 1]; ++i) {
        std::vector<VoxelIndex>& vox = clusters[run_cluster[i]].voxels;
        for (int x = runs[i].x0; x <= runs[i].x1; ++x) vox.emplace_back(grid.min_index + VoxelIndex(x, y, z));
      }
    }
  const double vol = grid.voxelVolume(), res = grid.resolution_m;
  for (std::size_t c = 0; c < clusters.size(); ++c) {
    const Sum& s = sums[c];
    const double n = static_cast<double>(s.n);
    clusters[c].centroid_W = Vec3((grid.min_index.x() + double(s.x) / n + 0.5) * res,
                                  (grid.min_index.y() + double(s.y) / n + 0.5) * res,
                                  (grid.min_index.z() + double(s.z) / n + 0.5) * res);
    clusters[c].volume_m3 = n * vol;
  }
  // Stable: clusters of equal size keep the order of their smallest linear index.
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

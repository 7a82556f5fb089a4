// Integrating one synthetic 640x480 frame (analytic boxes, tests/common/synthetic_boxes.hpp) and
// scanning the exploration volume for unknown voxels: fast backend vs octomap::OcTree.
// `nbv bench map` measures the same on the rendered start view of shelf_cabinet.
#include <benchmark/benchmark.h>
#include <octomap/OcTree.h>

#include "nbv/map/clusters.hpp"
#include "nbv/map/occupancy_map.hpp"
#include "synthetic_boxes.hpp"

namespace {

using namespace nbv;

const Aabb kVolume{Vec3(0.5, -0.75, 0.0), Vec3(2.0, 0.75, 1.3)};

const PointCloud& frame() {
  static const PointCloud pc = [] {
    const std::vector<Aabb> boxes = {Aabb{Vec3(-1, -2, -0.02), Vec3(3, 2, 0.0)},        // floor
                                     Aabb{Vec3(2.3, -1.4, 0.0), Vec3(2.4, 1.4, 1.9)},   // back wall
                                     Aabb{Vec3(0.9, -0.6, 0.0), Vec3(1.4, -0.1, 0.8)},  // cabinet
                                     Aabb{Vec3(1.5, 0.1, 0.0), Vec3(1.9, 0.6, 1.2)}};   // shelf
    Rng rng(3);
    return map::test::renderBoxes(map::test::lookAt(Vec3(0.3, 0.17, 1.2), Vec3(1.4, 0.0, 0.5)), boxes, 640, 480,
                                  3.5, &rng);
  }();
  return pc;
}

map::MapConfig config(double res) {
  map::MapConfig c;
  c.resolution_m = res;
  return c;
}

octomap::Pointcloud filtered(const map::OccupancyMap& m) {
  octomap::Pointcloud pc;
  for (const Vec3f& p : frame().points_W)
    if (m.filterVolume().contains(p.cast<double>())) pc.push_back(p.x(), p.y(), p.z());
  return pc;
}

void BM_IntegrateFast(benchmark::State& st) {
  const double res = st.range(0) / 1000.0;
  map::MapConfig c = config(res);
  c.threads = static_cast<unsigned>(st.range(1));
  auto m = map::makeOccupancyMap(c, kVolume);
  m->integrate(frame());  // warm-up: buffers sized once, as in an exploration loop
  for (auto _ : st) {
    st.PauseTiming();
    m->clear();
    st.ResumeTiming();
    m->integrate(frame());
    benchmark::DoNotOptimize(m->explorationStates().data());
  }
}

void BM_IntegrateOctomap(benchmark::State& st) {
  const double res = st.range(0) / 1000.0;
  const bool discretize = st.range(1) != 0;
  auto probe = map::makeOccupancyMap(config(res), kVolume);
  const octomap::Pointcloud pc = filtered(*probe);
  const Vec3& o = frame().origin_W;
  const octomap::point3d origin(float(o.x()), float(o.y()), float(o.z()));
  octomap::OcTree t(res);
  t.insertPointCloud(pc, origin, -1.0, false, discretize);
  for (auto _ : st) {
    st.PauseTiming();
    t.clear();
    st.ResumeTiming();
    t.insertPointCloud(pc, origin, -1.0, false, discretize);
    benchmark::DoNotOptimize(t.size());
  }
}

void BM_UnknownScanFast(benchmark::State& st) {
  auto m = map::makeOccupancyMap(config(st.range(0) / 1000.0), kVolume);
  m->integrate(frame());
  std::vector<map::VoxelIndex> u;
  for (auto _ : st) {
    m->unknownVoxels(u);
    benchmark::DoNotOptimize(u.data());
  }
  st.SetItemsProcessed(static_cast<int64_t>(st.iterations() * m->explorationGrid().count()));
}

void BM_UnknownScanOctomapSearch(benchmark::State& st) {
  const double res = st.range(0) / 1000.0;
  auto probe = map::makeOccupancyMap(config(res), kVolume);
  octomap::OcTree t(res);
  const Vec3& o = frame().origin_W;
  t.insertPointCloud(filtered(*probe), octomap::point3d(float(o.x()), float(o.y()), float(o.z())), -1.0, false, false);
  const map::VoxelGrid& g = probe->explorationGrid();
  std::vector<map::VoxelIndex> u;
  for (auto _ : st) {
    u.clear();
    for (int z = 0; z < g.dims.z(); ++z)
      for (int y = 0; y < g.dims.y(); ++y)
        for (int x = 0; x < g.dims.x(); ++x) {
          const map::VoxelIndex v = g.min_index + map::VoxelIndex(x, y, z);
          if (!t.search(octomap::OcTreeKey(v.x() + 32768, v.y() + 32768, v.z() + 32768))) u.push_back(v);
        }
    benchmark::DoNotOptimize(u.size());
  }
  st.SetItemsProcessed(static_cast<int64_t>(st.iterations() * g.count()));
}

void BM_ClusterFast(benchmark::State& st) {
  auto m = map::makeOccupancyMap(config(st.range(0) / 1000.0), kVolume);
  m->integrate(frame());
  const auto unknown = m->unknownVoxels();
  for (auto _ : st) benchmark::DoNotOptimize(map::clusterUnknown(unknown, m->explorationGrid()).size());
  st.SetItemsProcessed(static_cast<int64_t>(st.iterations() * m->explorationGrid().count()));
}

}  // namespace

BENCHMARK(BM_IntegrateFast)->Args({10, 0})->Args({20, 0})->Args({40, 0})->Args({20, 1})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_IntegrateOctomap)->Args({10, 0})->Args({20, 0})->Args({40, 0})->Args({20, 1})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_UnknownScanFast)->Arg(10)->Arg(20)->Arg(40)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_UnknownScanOctomapSearch)->Arg(10)->Arg(20)->Arg(40)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ClusterFast)->Arg(20)->Arg(40)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();

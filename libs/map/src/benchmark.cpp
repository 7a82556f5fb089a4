#include "nbv/map/benchmark.hpp"

#include <octomap/OcTree.h>

#include <time.h>

#include <algorithm>
#include <functional>

#include "internal.hpp"
#include "octree_keys.hpp"
#include "nbv/core/error.hpp"
#include "nbv/core/timer.hpp"
#include "nbv/map/clusters.hpp"

namespace nbv::map {
namespace {

MapBenchRow row(const char* case_name, double res, const char* impl) {
  MapBenchRow r;
  r.case_name = case_name;
  r.resolution_m = res;
  r.impl = impl;
  return r;
}

double cpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::unique_ptr<octomap::OcTree> makeTree(const MapConfig& c) {
  auto t = std::make_unique<octomap::OcTree>(c.resolution_m);
  t->setProbHit(c.prob_hit);
  t->setProbMiss(c.prob_miss);
  t->setClampingThresMin(c.clamp_min);
  t->setClampingThresMax(c.clamp_max);
  t->setOccupancyThres(c.occupancy_threshold);
  return t;
}

VoxelState treeState(const octomap::OcTree& t, const VoxelIndex& v) {
  const octomap::OcTreeNode* n =
      t.search(detail::toKey(v, detail::keyOffset(t)));
  if (!n) return VoxelState::Unknown;
  return t.isNodeOccupied(n) ? VoxelState::Occupied : VoxelState::Free;
}

double agreementWith(const octomap::OcTree& ref, const VoxelGrid& g,
                     const std::function<VoxelState(std::size_t, const VoxelIndex&)>& state) {
  std::size_t same = 0;
  for (std::size_t i = 0; i < g.count(); ++i) {
    const VoxelIndex v = g.fromLinear(i);
    same += state(i, v) == treeState(ref, v);
  }
  return double(same) / double(g.count());
}

}  // namespace

std::vector<MapBenchRow> runMapBenchmarks(const PointCloud& cloud, const Aabb& volume, const MapBenchOptions& opt) {
  if (opt.repeat < 1) throw InputError("", "repeat", "must be >= 1, got " + std::to_string(opt.repeat));
  std::vector<MapBenchRow> rows;
  for (double res : opt.resolutions_m) {
    MapConfig cfg;
    cfg.resolution_m = res;
    cfg.threads = opt.threads;
    cfg.discretize = false;  // "fast" is the exact one; fast_discretize below
    // These rows compare with insertPointCloud on the filtered cloud, which drops far points.
    cfg.far_points = "drop";
    cfg.validate("bench");
    auto probe = makeOccupancyMap(cfg, volume);
    const detail::PreparedScan scan = detail::prepareScan(cloud, cfg, probe->filterVolume());
    octomap::Pointcloud pc;
    pc.reserve(scan.size());
    for (std::size_t i = 0; i < scan.size(); ++i) pc.push_back(scan.xyz[3 * i], scan.xyz[3 * i + 1], scan.xyz[3 * i + 2]);
    const octomap::point3d origin(scan.origin[0], scan.origin[1], scan.origin[2]);
    probe.reset();

    MapBenchRow oct = row("integrate", res, "octomap"), disc = row("integrate", res, "octomap_discretize"),
                fast = row("integrate", res, "fast"), fast_disc = row("integrate", res, "fast_discretize");
    // One map per implementation, warmed up by a first insertion and cleared before every timed
    // one: fresh multi-megabyte buffers would add page faults (about 10 us per 4 KiB page on this
    // VM) to both sides, which an exploration loop reusing its map does not pay.
    std::unique_ptr<octomap::OcTree> ref = makeTree(cfg), ref_disc = makeTree(cfg);
    std::unique_ptr<OccupancyMap> fmap = makeOccupancyMap(cfg, volume);
    MapConfig cfg_disc = cfg;
    cfg_disc.discretize = true;
    std::unique_ptr<OccupancyMap> fmap_disc = makeOccupancyMap(cfg_disc, volume);
    ref->insertPointCloud(pc, origin, -1.0, false, false);
    ref_disc->insertPointCloud(pc, origin, -1.0, false, true);
    fmap->integrate(cloud);
    fmap_disc->integrate(cloud);
    // One timed insertion into a cleared map, as wall and process CPU time.
    auto timed = [](MapBenchRow& row, const auto& clear, const auto& insert) {
      clear();
      const double c0 = cpuMs();
      Stopwatch sw;
      insert();
      row.samples.push_back(sw.elapsedMs());
      row.cpu_samples.push_back(cpuMs() - c0);
    };
    for (int r = 0; r < opt.repeat; ++r) {
      // Interleaved so that load from other processes hits all four alike.
      timed(oct, [&] { ref->clear(); }, [&] { ref->insertPointCloud(pc, origin, -1.0, false, false); });
      timed(disc, [&] { ref_disc->clear(); }, [&] { ref_disc->insertPointCloud(pc, origin, -1.0, false, true); });
      timed(fast, [&] { fmap->clear(); }, [&] { fmap->integrate(cloud); });
      timed(fast_disc, [&] { fmap_disc->clear(); }, [&] { fmap_disc->integrate(cloud); });
    }
    const VoxelGrid& g = fmap->explorationGrid();
    oct.agreement = 1.0;
    disc.agreement = agreementWith(*ref, g, [&](std::size_t, const VoxelIndex& v) { return treeState(*ref_disc, v); });
    fast.agreement = agreementWith(*ref, g, [&](std::size_t i, const VoxelIndex&) { return fmap->explorationStates()[i]; });
    fast_disc.agreement =
        agreementWith(*ref_disc, g, [&](std::size_t i, const VoxelIndex&) { return fmap_disc->explorationStates()[i]; });
    fmap_disc.reset();
    for (MapBenchRow* r : {&oct, &disc, &fast, &fast_disc}) {
      r->median = median(r->samples);
      r->cpu_median_ms = median(r->cpu_samples);
      r->voxels = g.count();
      rows.push_back(*r);
    }
    ref_disc.reset();

    // Far points (issue 21): the same cloud under far_points: carve, against the octomap backend
    // (the reference: insertPointCloud's sets plus computeRayKeys on the cut free-only rays), and
    // under drop, the time carving adds. Only when the cloud has points beyond the filter volume.
    MapConfig carve_cfg = cfg;
    carve_cfg.far_points = "carve";
    if (detail::prepareScan(cloud, carve_cfg, fmap->filterVolume()).stats.far_points_carved > 0) {
      struct Impl {
        const char* name;
        std::string backend, far;
        bool discretize;
        MapBenchRow row;
        std::unique_ptr<OccupancyMap> map;
      };
      std::vector<Impl> impls;
      for (const bool d : {false, true}) {
        impls.push_back({d ? "octomap_carve_discretize" : "octomap_carve", "octomap", "carve", d, {}, nullptr});
        impls.push_back({d ? "fast_drop_discretize" : "fast_drop", "fast", "drop", d, {}, nullptr});
        impls.push_back({d ? "fast_carve_discretize" : "fast_carve", "fast", "carve", d, {}, nullptr});
      }
      for (Impl& im : impls) {
        im.row = row("integrate_far", res, im.name);
        MapConfig c = cfg;
        c.backend = im.backend;
        c.far_points = im.far;
        c.discretize = im.discretize;
        im.map = makeOccupancyMap(c, volume);
        im.map->integrate(cloud);  // warm-up, as above
      }
      for (int r = 0; r < opt.repeat; ++r)
        for (Impl& im : impls) timed(im.row, [&] { im.map->clear(); }, [&] { im.map->integrate(cloud); });
      for (Impl& im : impls) {
        // Agreement with the octomap backend in the same far_points and discretize mode: the
        // carve rows against octomap_carve(_discretize), the drop rows against insertPointCloud.
        const OccupancyMap* ref_map = nullptr;
        for (const Impl& other : impls)
          if (other.backend == "octomap" && other.discretize == im.discretize) ref_map = other.map.get();
        if (im.far == "carve") {
          std::size_t same = 0;
          for (std::size_t i = 0; i < g.count(); ++i)
            same += im.map->explorationStates()[i] == ref_map->explorationStates()[i] &&
                    im.map->logOdds(g.fromLinear(i)) == ref_map->logOdds(g.fromLinear(i));
          im.row.agreement = double(same) / double(g.count());
        } else {
          std::unique_ptr<octomap::OcTree> t = makeTree(cfg);
          t->insertPointCloud(pc, origin, -1.0, false, im.discretize);
          im.row.agreement =
              agreementWith(*t, g, [&](std::size_t i, const VoxelIndex&) { return im.map->explorationStates()[i]; });
        }
      }
      for (Impl& im : impls) {
        im.row.median = median(im.row.samples);
        im.row.cpu_median_ms = median(im.row.cpu_samples);
        im.row.voxels = g.count();
        rows.push_back(im.row);
      }
      // The walk those times pay for: carve adds the free-only rays' steps to the points'.
      for (const bool d : {false, true}) {
        MapConfig c = carve_cfg;
        c.discretize = d;
        const detail::WalkCount w = detail::countOctomapWalk(cloud, c, volume);
        MapBenchRow points = row("walk_steps", res, d ? "point_rays_discretize" : "point_rays");
        MapBenchRow free = row("walk_steps", res, d ? "free_only_rays_discretize" : "free_only_rays");
        points.rays = w.point_rays, points.keys = w.point_keys;
        free.rays = w.free_rays, free.keys = w.free_keys;
        for (MapBenchRow* r : {&points, &free}) {
          r->voxels = g.count();
          rows.push_back(*r);
        }
      }
    }

    // Unknown extraction over the exploration volume, on the map both just built.
    MapBenchRow search = row("unknown_scan", res, "octomap_search"), scan_fast = row("unknown_scan", res, "fast"),
                clus = row("cluster", res, "fast");
    std::size_t n_search = 0, n_fast = 0;
    std::vector<VoxelIndex> unknown, u;
    for (int r = 0; r < opt.repeat + 1; ++r) {  // the first round only sizes the output vectors
      Stopwatch sw;
      u.clear();
      for (int z = 0; z < g.dims.z(); ++z)
        for (int y = 0; y < g.dims.y(); ++y)
          for (int x = 0; x < g.dims.x(); ++x) {
            const VoxelIndex v = g.min_index + VoxelIndex(x, y, z);
            if (treeState(*ref, v) == VoxelState::Unknown) u.push_back(v);
          }
      const double t_search = sw.elapsedMs() * 1e6 / double(g.count());
      n_search = u.size();

      sw.reset();
      fmap->unknownVoxels(unknown);
      const double t_fast = sw.elapsedMs() * 1e6 / double(g.count());
      n_fast = unknown.size();

      sw.reset();
      const auto clusters = clusterUnknown(unknown, g);
      const double t_clus = sw.elapsedMs() * 1e6 / double(g.count());
      if (r == 0) continue;
      search.samples.push_back(t_search);
      scan_fast.samples.push_back(t_fast);
      clus.samples.push_back(t_clus);
    }
    if (n_search != n_fast)
      throw RunError("bench map: unknown voxel counts differ (octomap " + std::to_string(n_search) + ", fast " +
                     std::to_string(n_fast) + ")");
    for (MapBenchRow* r : {&search, &scan_fast, &clus}) {
      r->median = median(r->samples);
      r->voxels = g.count();
      rows.push_back(*r);
    }
  }
  return rows;
}

}  // namespace nbv::map

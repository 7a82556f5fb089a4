#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

#include <octomap/OcTree.h>
#include <unistd.h>

#include "nbv/core/error.hpp"
#include "nbv/map/benchmark.hpp"
#include "nbv/map/clusters.hpp"
#include "nbv/map/occupancy_map.hpp"
#include "nbv/map/octomap_binary.hpp"
#include "../../common/synthetic_boxes.hpp"

namespace nbv::map {
namespace {

using test::lookAt;
using test::renderBoxes;

const Aabb kVolume{Vec3(-0.5, -0.5, -0.5), Vec3(0.5, 0.5, 0.5)};  // filter volume [-1, 1]^3
const Aabb kBox{Vec3(0.1, -0.15, -0.15), Vec3(0.3, 0.15, 0.15)};
const Aabb kWall{Vec3(0.8, -0.99, -0.99), Vec3(0.9, 0.99, 0.99)};  // between the two volumes

/// "fast", "octomap", or "fast_sparse": the fast backend with a zero dense budget, so that it
/// stores the filter grid in sparse blocks.
MapConfig cfg(const std::string& backend, double res = 0.04) {
  MapConfig c;
  c.backend = backend == "fast_sparse" ? "fast" : backend;
  if (backend == "fast_sparse") c.dense_budget_mb = 0;
  c.resolution_m = res;
  return c;
}

std::string tmpPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("nbv_map_test_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

class BothBackends : public ::testing::TestWithParam<std::string> {};

TEST_P(BothBackends, BoxSeenFromOnePose) {
  auto map = makeOccupancyMap(cfg(GetParam()), kVolume);
  const Isometry3 T = lookAt(Vec3(-0.9, 0, 0), Vec3(0, 0, 0));
  const PointCloud pc = renderBoxes(T, {kBox, kWall});
  const IntegrationStats st = map->integrate(pc);
  EXPECT_EQ(st.points_in, pc.size());
  EXPECT_EQ(st.points_used, pc.size());
  // Visible face x = 0.1 lies in voxel column x index 2 ([0.08, 0.12)).
  std::size_t face = 0, face_occ = 0, occ_elsewhere = 0;
  const VoxelGrid& g = map->explorationGrid();
  for (std::size_t i = 0; i < g.count(); ++i) {
    const VoxelIndex v = g.fromLinear(i);
    const Vec3 c = g.center(v);
    const bool on_face = v.x() == 2 && std::abs(c.y()) < 0.13 && std::abs(c.z()) < 0.13;
    const VoxelState s = map->explorationStates()[i];
    if (on_face) {
      ++face;
      face_occ += s == VoxelState::Occupied;
    } else if (s == VoxelState::Occupied && !(v.x() == 2 && std::abs(c.y()) < 0.17 && std::abs(c.z()) < 0.17)) {
      ++occ_elsewhere;
    }
  }
  EXPECT_GT(face, 30u);
  EXPECT_EQ(face_occ, face);
  EXPECT_EQ(occ_elsewhere, 0u);
  EXPECT_EQ(map->stateAt(Vec3(-0.3, 0, 0)), VoxelState::Free);     // between camera and box
  EXPECT_EQ(map->stateAt(Vec3(0.0, 0.05, -0.05)), VoxelState::Free);
  EXPECT_EQ(map->stateAt(Vec3(0.4, 0.0, 0.0)), VoxelState::Unknown);   // behind the box
  EXPECT_EQ(map->stateAt(Vec3(-0.4, 0.45, 0.45)), VoxelState::Unknown);  // outside the frustum
  // Rays to the wall (outside the exploration volume, inside the filter volume) carve free space
  // inside (paper Fig. 2b).
  EXPECT_EQ(map->stateAt(Vec3(0.45, 0.3, 0.0)), VoxelState::Free);
  const VolumeStats vs = map->stats();
  EXPECT_EQ(vs.voxels, g.count());
  EXPECT_EQ(vs.unknown + vs.free + vs.occupied, vs.voxels);
  EXPECT_GT(vs.free, 1000u);
  EXPECT_EQ(map->unknownVoxels().size(), vs.unknown);
  EXPECT_NEAR(vs.knownFraction(), double(vs.known()) / double(vs.voxels), 1e-12);
}

TEST_P(BothBackends, ClearForgetsEverything) {
  auto map = makeOccupancyMap(cfg(GetParam()), kVolume);
  const PointCloud pc = renderBoxes(lookAt(Vec3(-0.9, 0, 0), Vec3(0, 0, 0)), {kBox, kWall});
  map->integrate(pc);
  const auto before = map->explorationStates();
  EXPECT_LT(map->stats().unknown, map->stats().voxels);
  map->clear();
  EXPECT_EQ(map->stats().unknown, map->stats().voxels);
  EXPECT_FALSE(map->logOdds(map->explorationGrid().indexOf(Vec3(-0.3, 0, 0))).has_value());
  map->integrate(pc);
  EXPECT_EQ(map->explorationStates(), before);
  std::vector<VoxelIndex> u(5, VoxelIndex::Zero());
  map->unknownVoxels(u);
  EXPECT_EQ(u, map->unknownVoxels());
}

TEST_P(BothBackends, FilterVolumeEqualToExplorationVolumeLosesTheWallRays) {
  MapConfig c = cfg(GetParam());
  c.filter_scale = 1.0;
  c.far_points = "drop";
  // Camera must be inside the (now smaller) filter volume.
  auto map = makeOccupancyMap(c, kVolume);
  const PointCloud pc = renderBoxes(lookAt(Vec3(-0.45, 0, 0), Vec3(0, 0, 0)), {kBox, kWall});
  const IntegrationStats st = map->integrate(pc);
  EXPECT_GT(st.dropped_outside_filter, 0u);
  EXPECT_EQ(st.far_points_carved, 0u);
  EXPECT_EQ(map->stateAt(Vec3(0.45, 0.3, 0.0)), VoxelState::Unknown);  // paper Fig. 2a
}

// The same scan under far_points: carve: the rays to the wall beyond the filter volume free the
// voxels up to the volume's boundary (OctoMap's max-range rule), and nothing beyond the
// boundary or at the wall is updated.
TEST_P(BothBackends, FarPointsCarveUpToTheFilterVolume) {
  MapConfig c = cfg(GetParam());
  c.filter_scale = 1.0;
  ASSERT_EQ(c.far_points, "carve");  // the default
  auto map = makeOccupancyMap(c, kVolume);
  const PointCloud pc = renderBoxes(lookAt(Vec3(-0.45, 0, 0), Vec3(0, 0, 0)), {kBox, kWall});
  const IntegrationStats st = map->integrate(pc);
  EXPECT_GT(st.far_points_carved, 100u);
  EXPECT_EQ(st.dropped_outside_filter, 0u);
  EXPECT_EQ(st.points_used + st.far_points_carved, pc.size());
  EXPECT_EQ(map->stateAt(Vec3(0.45, 0.3, 0.0)), VoxelState::Free);  // paper Fig. 2a's lost voxel
  const float miss = static_cast<float>(std::log(c.prob_miss / (1 - c.prob_miss)));
  EXPECT_FLOAT_EQ(*map->logOdds(map->explorationGrid().indexOf(Vec3(0.45, 0.3, 0.0))), miss);
  // Only the box is occupied: the wall's points update no endpoint.
  const VoxelGrid& g = map->filterGrid();
  for (std::size_t i = 0; i < g.count(); ++i) {
    const VoxelIndex v = g.fromLinear(i);
    if (map->state(v) == VoxelState::Occupied) {
      EXPECT_LT(g.center(v).x(), 0.35) << v.transpose();
    }
  }
  // The outermost layer of the grid: its centres lie inside the volume, and the rays reach it.
  EXPECT_EQ(map->stateAt(Vec3(0.49, 0.3, 0.0)), VoxelState::Free);
}

// A voxel that is some point's endpoint in a scan is never freed in that scan, also by a
// free-only ray (far point or no-return) that crosses it; the ray frees the voxels before and
// after it (OctoMap's computeUpdate: occupied keys are removed from the free set).
TEST_P(BothBackends, FreeOnlyRaysNeverFreeThisScansEndpoints) {
  for (const bool no_return : {false, true}) {
    auto map = makeOccupancyMap(cfg(GetParam()), kVolume);
    PointCloud pc;
    pc.origin_W = Vec3(-0.3, 0.01, 0.01);
    pc.points_W.push_back(Vec3f(0.1f, 0.01f, 0.01f));  // endpoint voxel V
    // through V to beyond the filter volume ([-1, 1]^3)
    (no_return ? pc.no_return_W : pc.points_W).push_back(Vec3f(2.5f, 0.01f, 0.01f));
    const IntegrationStats st = map->integrate(pc);
    EXPECT_EQ(st.far_points_carved, no_return ? 0u : 1u);
    EXPECT_EQ(st.no_return_used, no_return ? 1u : 0u);
    EXPECT_EQ(st.no_return_in, no_return ? 1u : 0u);
    const MapConfig c = cfg(GetParam());
    const float hit = static_cast<float>(std::log(c.prob_hit / (1 - c.prob_hit)));
    const float miss = static_cast<float>(std::log(c.prob_miss / (1 - c.prob_miss)));
    const VoxelGrid& g = map->filterGrid();
    EXPECT_FLOAT_EQ(*map->logOdds(g.indexOf(Vec3(0.1, 0.01, 0.01))), hit) << no_return;
    EXPECT_FLOAT_EQ(*map->logOdds(g.indexOf(Vec3(0.0, 0.01, 0.01))), miss) << no_return;
    EXPECT_FLOAT_EQ(*map->logOdds(g.indexOf(Vec3(0.5, 0.01, 0.01))), miss) << no_return;
    EXPECT_FLOAT_EQ(*map->logOdds(g.indexOf(Vec3(0.95, 0.01, 0.01))), miss) << no_return;
    EXPECT_EQ(map->stats().occupied, 1u) << no_return;
  }
}

// No-return rays: free-only, cut at the filter volume, the same in both far_points modes; NaN
// and absurd ends are dropped and counted; a scan of no-return rays alone is integrated. (That
// an empty no_return_W changes nothing is the agreement tests' and the other tests' business:
// they integrate clouds without it.)
TEST_P(BothBackends, NoReturnRaysFreeWithoutEndpoint) {
  for (const std::string mode : {"carve", "drop"}) {
    MapConfig c = cfg(GetParam());
    c.far_points = mode;
    auto map = makeOccupancyMap(c, kVolume);
    PointCloud pc;
    pc.origin_W = Vec3(-0.9, 0.0, 0.0);
    pc.no_return_W.push_back(Vec3f(0.3f, 0.02f, 0.02f));  // inside the filter volume
    pc.no_return_W.push_back(Vec3f(3.0f, 0.3f, 0.3f));    // beyond it
    pc.no_return_W.push_back(Vec3f(std::numeric_limits<float>::quiet_NaN(), 0, 0));
    pc.no_return_W.push_back(Vec3f(1e6f, 0, 0));
    const IntegrationStats st = map->integrate(pc);
    EXPECT_EQ(st.no_return_in, 4u) << mode;
    EXPECT_EQ(st.no_return_used, 2u) << mode;
    EXPECT_EQ(st.dropped_invalid, 2u) << mode;
    EXPECT_EQ(st.points_used, 0u);
    EXPECT_EQ(map->stats().occupied, 0u) << mode;
    EXPECT_EQ(map->stateAt(Vec3(0.0, 0.01, 0.01)), VoxelState::Free) << mode;
    // The ray's own end voxel is not updated (computeRayKeys excludes the end key).
    EXPECT_EQ(map->stateAt(Vec3(0.3, 0.02, 0.02)), VoxelState::Unknown) << mode;
    EXPECT_EQ(map->stateAt(Vec3(0.4, 0.03, 0.03)), VoxelState::Unknown) << mode;
    EXPECT_EQ(map->state(map->filterGrid().indexOf(Vec3(0.9, 0.1385, 0.1385))), VoxelState::Free) << mode;

  }
}

TEST_P(BothBackends, BadInput) {
  auto map = makeOccupancyMap(cfg(GetParam()), kVolume);
  PointCloud empty;
  empty.origin_W = Vec3(5, 5, 5);  // an empty cloud is a no-op, even with a bad origin
  EXPECT_NO_THROW(map->integrate(empty));
  EXPECT_EQ(map->stats().unknown, map->stats().voxels);

  PointCloud pc = renderBoxes(lookAt(Vec3(-0.9, 0, 0), Vec3(0, 0, 0)), {kBox, kWall}, 40, 30);
  const std::size_t good = pc.size();
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  pc.points_W.push_back(Vec3f(nan, 0, 0));
  pc.points_W.push_back(Vec3f(0, inf, 0));
  pc.points_W.push_back(Vec3f(1e6f, 0, 0));
  pc.points_W.push_back(Vec3f(0, 0, 3.0f));  // outside the filter volume
  const IntegrationStats st = map->integrate(pc);
  EXPECT_EQ(st.dropped_invalid, 3u);
  EXPECT_EQ(st.dropped_outside_filter, 0u);
  EXPECT_EQ(st.far_points_carved, 1u);  // far_points: carve (the default)
  EXPECT_EQ(st.points_used, good);
  MapConfig drop = cfg(GetParam());
  drop.far_points = "drop";
  const IntegrationStats sd = makeOccupancyMap(drop, kVolume)->integrate(pc);
  EXPECT_EQ(sd.dropped_outside_filter, 1u);
  EXPECT_EQ(sd.far_points_carved, 0u);
  PointCloud only_bad_returns;
  only_bad_returns.origin_W = Vec3(std::nan(""), 0, 0);
  only_bad_returns.no_return_W.push_back(Vec3f(0, 0, 0));  // a no-return ray alone is a scan
  EXPECT_THROW(map->integrate(only_bad_returns), InputError);

  PointCloud bad = pc;
  bad.origin_W = Vec3(std::nan(""), 0, 0);
  EXPECT_THROW(map->integrate(bad), InputError);
  bad.origin_W = Vec3(0, 0, 500.0);  // far beyond absurd_range_m of the filter volume
  try {
    map->integrate(bad);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("origin"), std::string::npos);
  }
}

TEST_P(BothBackends, MaxRangeGivesFreeRayWithoutEndpoint) {
  MapConfig c = cfg(GetParam());
  c.max_range_m = 0.6;
  auto map = makeOccupancyMap(c, kVolume);
  const IntegrationStats st = map->integrate(renderBoxes(lookAt(Vec3(-0.9, 0, 0), Vec3(0, 0, 0)), {kBox, kWall}));
  EXPECT_EQ(st.truncated_max_range, st.points_used);
  EXPECT_EQ(map->stats().occupied, 0u);
  EXPECT_EQ(map->stateAt(Vec3(-0.5, 0, 0)), VoxelState::Free);
  EXPECT_EQ(map->stateAt(Vec3(-0.2, 0, 0)), VoxelState::Unknown);  // beyond 0.6 m from the camera
}

TEST_P(BothBackends, EndpointVoxelIsOccupiedOnlyAndUpdatedOncePerScan) {
  auto map = makeOccupancyMap(cfg(GetParam()), kVolume);
  PointCloud pc;
  pc.origin_W = Vec3(-0.3, 0.01, 0.01);
  // Two rays: the first ends in voxel V; the second passes through V to a farther point.
  pc.points_W.push_back(Vec3f(0.1f, 0.01f, 0.01f));
  pc.points_W.push_back(Vec3f(0.3f, 0.01f, 0.01f));
  pc.points_W.push_back(Vec3f(0.1f, 0.015f, 0.015f));  // same voxel again: still one update
  map->integrate(pc);
  const MapConfig c = cfg(GetParam());
  const float hit = static_cast<float>(std::log(c.prob_hit / (1 - c.prob_hit)));
  const float miss = static_cast<float>(std::log(c.prob_miss / (1 - c.prob_miss)));
  const VoxelIndex v = map->explorationGrid().indexOf(Vec3(0.1, 0.01, 0.01));
  ASSERT_TRUE(map->logOdds(v).has_value());
  EXPECT_FLOAT_EQ(*map->logOdds(v), hit);
  const VoxelIndex f = map->explorationGrid().indexOf(Vec3(0.0, 0.01, 0.01));
  EXPECT_FLOAT_EQ(*map->logOdds(f), miss);  // traversed by three rays, updated once
  map->integrate(pc);
  EXPECT_FLOAT_EQ(*map->logOdds(v), hit + hit);
  EXPECT_FLOAT_EQ(*map->logOdds(f), miss + miss);
  for (int i = 0; i < 20; ++i) map->integrate(pc);
  EXPECT_FLOAT_EQ(*map->logOdds(v), static_cast<float>(std::log(0.971 / 0.029)));  // clamped
  EXPECT_FLOAT_EQ(*map->logOdds(f), static_cast<float>(std::log(0.1192 / 0.8808)));
}

// A resolution with more significant digits than a stream prints by default reads back exactly:
// the file's header carries every digit, and a file of another resolution is refused naming both.
TEST_P(BothBackends, FilesKeepEveryDigitOfTheResolution) {
  MapConfig c = cfg(GetParam());
  c.resolution_m = 0.1000004;
  auto map = makeOccupancyMap(c, kVolume);
  Rng rng(3);
  map->integrate(renderBoxes(lookAt(Vec3(-0.9, 0.1, 0.2), Vec3(0, 0, 0)), {kBox, kWall}, 80, 60, 3.5, &rng));
  for (const std::string ext : {"bt", "ot"}) {
    const std::string path = tmpPath("digits." + ext);
    map->save(path);
    std::unique_ptr<OccupancyMap> back;
    ASSERT_NO_THROW(back = loadOccupancyMap(path, c, kVolume)) << ext;
    EXPECT_EQ(back->explorationStates(), map->explorationStates()) << ext;
    MapConfig other = c;
    other.resolution_m = 0.1;
    try {
      loadOccupancyMap(path, other, kVolume);
      ADD_FAILURE() << ext << ": a file of resolution 0.1000004 loaded at 0.1";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("0.1000004"), std::string::npos) << e.what();
    }
    std::remove(path.c_str());
  }
}

TEST_P(BothBackends, FileRoundTrip) {
  auto map = makeOccupancyMap(cfg(GetParam()), kVolume);
  Rng rng(7);
  map->integrate(renderBoxes(lookAt(Vec3(-0.9, 0.1, 0.2), Vec3(0, 0, 0)), {kBox, kWall}, 160, 120, 3.5, &rng));
  map->integrate(renderBoxes(lookAt(Vec3(-0.2, -0.9, 0.3), Vec3(0, 0, 0)), {kBox, kWall}, 160, 120, 3.5, &rng));
  for (const std::string ext : {"bt", "ot"}) {
    const std::string path = tmpPath("rt." + ext);
    map->save(path);
    for (const std::string backend : {"fast", "fast_sparse", "octomap"}) {
      auto back = loadOccupancyMap(path, cfg(backend), kVolume);
      const VoxelGrid& g = map->filterGrid();
      std::size_t diff_state = 0, diff_lo = 0;
      for (std::size_t i = 0; i < g.count(); ++i) {
        const VoxelIndex v = g.fromLinear(i);
        if (map->state(v) != back->state(v)) ++diff_state;
        if (ext == "ot" && map->logOdds(v) != back->logOdds(v)) ++diff_lo;
      }
      EXPECT_EQ(diff_state, 0u) << ext << " -> " << backend;
      EXPECT_EQ(diff_lo, 0u) << ext << " -> " << backend;
      EXPECT_EQ(back->explorationStates(), map->explorationStates()) << ext << " -> " << backend;
    }
    std::remove(path.c_str());
  }
}

// The map message's payload (both ROS nodes publish it): OctoMap reads it back as the map, voxel
// for voxel, with OctoMap's type id and the map's resolution.
TEST_P(BothBackends, TheOctomapMessagePayloadIsTheMap) {
  auto map = makeOccupancyMap(cfg(GetParam()), kVolume);
  Rng rng(7);
  map->integrate(renderBoxes(lookAt(Vec3(-0.9, 0.1, 0.2), Vec3(0, 0, 0)), {kBox, kWall}, 160, 120, 3.5, &rng));
  const OctomapBinary msg = octomapBinary(*map);
  EXPECT_EQ(msg.id, "OcTree");
  EXPECT_EQ(msg.resolution, map->resolution());
  octomap::OcTree tree(msg.resolution);
  std::istringstream in(std::string(msg.data.begin(), msg.data.end()));
  ASSERT_TRUE(tree.readBinaryData(in));
  const VoxelGrid& g = map->filterGrid();
  std::size_t counts[3] = {0, 0, 0}, wrong = 0;
  for (std::size_t i = 0; i < g.count(); ++i) {
    const VoxelIndex v = g.fromLinear(i);
    const Vec3 c = g.center(v);
    const octomap::OcTreeNode* n = tree.search(c.x(), c.y(), c.z());
    const VoxelState read = !n ? VoxelState::Unknown : tree.isNodeOccupied(n) ? VoxelState::Occupied : VoxelState::Free;
    ++counts[int(map->state(v))];
    if (read != map->state(v)) ++wrong;
  }
  EXPECT_EQ(wrong, 0u);
  EXPECT_GT(counts[int(VoxelState::Occupied)], 100u);
  EXPECT_GT(counts[int(VoxelState::Free)], 1000u);
}

// A camera outside the filter volume is a pose (the arm swings behind its base): its rays carve
// the volume as OctoMap's do. Only an origin farther than absurd_range_m from the volume (a
// broken transform) or not finite is refused, naming absurd_range_m.
TEST_P(BothBackends, AnOriginOutsideTheFilterVolumeIsRefusedOnlyBeyondAbsurdRange) {
  MapConfig c = cfg(GetParam());
  c.absurd_range_m = 3.0;
  auto map = makeOccupancyMap(c, kVolume);  // filter volume [-1, 1]^3
  const PointCloud near = renderBoxes(lookAt(Vec3(-2.5, 0, 0), Vec3(0, 0, 0)), {kBox, kWall});
  const IntegrationStats st = map->integrate(near);  // 1.5 m outside the filter volume
  EXPECT_GT(st.points_used, 0u);
  EXPECT_EQ(map->stateAt(Vec3(-0.4, 0, 0)), VoxelState::Free);
  PointCloud far = near;
  far.origin_W = Vec3(-4.01, 0, 0);  // 3.01 m from the filter volume
  try {
    map->integrate(far);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("absurd_range_m = 3"), std::string::npos) << e.what();
  }
  far.origin_W = Vec3(-3.99, 0, 0);
  EXPECT_NO_THROW(map->integrate(far));
}

INSTANTIATE_TEST_SUITE_P(Map, BothBackends, ::testing::Values("fast", "fast_sparse", "octomap"));

// A resolution that does not divide the exploration volume: the map keeps the voxels whose centres
// lie in the box and measures on the box they fill; the warning names both boxes (issue 24's case:
// 0.25 m voxels on 0.6 x 0.8 x 0.5 m, 0.24 m^3 declared, 0.25 m^3 in voxels).
TEST(ExplorationVolume, ThatIsNotWholeVoxelsSnapsToTheGridWithAWarningNamingBothBoxes) {
  const Aabb box{Vec3(0.7, -0.4, 0.4), Vec3(1.3, 0.4, 0.9)};
  auto map = makeOccupancyMap(cfg("fast", 0.25), box);
  const VoxelGrid& g = map->explorationGrid();
  const Aabb snapped = map->explorationGridBox();
  EXPECT_NEAR(snapped.volume(), static_cast<double>(g.count()) * g.voxelVolume(), 1e-12);
  EXPECT_NEAR(snapped.volume(), 0.25, 1e-12);
  EXPECT_NEAR(map->explorationVolume().volume(), 0.24, 1e-12);  // the declared box stays as declared
  const VolumeStats st = map->stats();
  EXPECT_EQ(st.unknown + st.free + st.occupied, g.count());
  const std::string w = map->gridSnapWarning();
  EXPECT_NE(w.find("[0.7, -0.4, 0.4] .. [1.3, 0.4, 0.9]"), std::string::npos) << w;
  EXPECT_NE(w.find("[0.75, -0.5, 0.5] .. [1.25, 0.5, 1]"), std::string::npos) << w;
  EXPECT_NE(w.find("map.resolution_m 0.25"), std::string::npos) << w;
  // Whole voxels (0.1 m divides every face): no warning, the two boxes are one.
  auto whole = makeOccupancyMap(cfg("fast", 0.1), box);
  EXPECT_EQ(whole->gridSnapWarning(), "");
  EXPECT_NEAR(whole->explorationGridBox().volume(), 0.24, 1e-9);
}

// Too coarse (no voxel centre in the box) or too fine (over 2^31 voxels): the message names the
// key and the box, and the caller adds the files.
TEST(ExplorationVolume, AResolutionTooCoarseOrTooFineNamesTheKeyAndTheVolume) {
  const Aabb box{Vec3(0.7, -0.4, 0.4), Vec3(1.3, 0.4, 0.9)};
  try {
    makeOccupancyMap(cfg("fast", 5.0), box);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("map.resolution_m: 5 m is too coarse"), std::string::npos) << m;
    EXPECT_NE(m.find("0.6 x 0.8 x 0.5 m"), std::string::npos) << m;
  }
  try {
    makeOccupancyMap(cfg("fast", 0.001), Aabb{Vec3(0, 0, 0), Vec3(2, 2, 2)});  // 4^3 m filter volume
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("map.resolution_m: 0.001 m is too fine"), std::string::npos) << m;
    EXPECT_NE(m.find("(max 2^31)"), std::string::npos) << m;
  }
}

TEST(MapStorage, DenseBudgetChoosesTheStorage) {
  // kVolume's filter grid at 40 mm: 50^3 voxels, 0.6 MiB of log-odds and states.
  MapConfig c = cfg("fast");
  EXPECT_NE(makeOccupancyMap(c, kVolume)->denseFilterStates(), nullptr);
  c.dense_budget_mb = 0.5;
  EXPECT_EQ(makeOccupancyMap(c, kVolume)->denseFilterStates(), nullptr);
  c.dense_budget_mb = 0.6;
  EXPECT_NE(makeOccupancyMap(c, kVolume)->denseFilterStates(), nullptr);
}

/// Fraction of exploration-volume voxels with equal state, and of those with equal log-odds.
struct Agreement {
  double state = 0, log_odds = 0;
  std::size_t occupied_mismatch = 0;
};
Agreement compare(const OccupancyMap& a, const OccupancyMap& b) {
  const VoxelGrid& g = a.explorationGrid();
  std::size_t same = 0, same_lo = 0, occ_mm = 0;
  for (std::size_t i = 0; i < g.count(); ++i) {
    const VoxelIndex v = g.fromLinear(i);
    const VoxelState sa = a.explorationStates()[i], sb = b.explorationStates()[i];
    same += sa == sb;
    same_lo += a.logOdds(v) == b.logOdds(v);
    occ_mm += (sa == VoxelState::Occupied) != (sb == VoxelState::Occupied);
    EXPECT_EQ(sa, a.state(v));
    EXPECT_EQ(sb, b.state(v));
  }
  return {double(same) / double(g.count()), double(same_lo) / double(g.count()), occ_mm};
}

TEST(MapAgreement, FastEqualsOctomapOnSyntheticScans) {
  const std::vector<Aabb> scene = {kBox, kWall, Aabb{Vec3(-0.99, -0.99, -0.99), Vec3(0.99, 0.99, -0.45)},
                                   Aabb{Vec3(-0.3, 0.2, -0.45), Vec3(-0.1, 0.4, 0.05)}};
  const std::vector<Isometry3> poses = {lookAt(Vec3(-0.9, 0.05, 0.3), Vec3(0, 0, 0)),
                                        lookAt(Vec3(0.2, -0.9, 0.4), Vec3(0, 0.1, 0)),
                                        lookAt(Vec3(0.6, 0.7, 0.5), Vec3(0, 0, -0.2)),
                                        lookAt(Vec3(-0.5, 0.8, 0.9), Vec3(0.1, 0, 0)),
                                        // outside the filter volume: rays enter it from beyond
                                        lookAt(Vec3(-2.6, 0.3, 0.4), Vec3(0, 0, 0)),
                                        lookAt(Vec3(1.5, -2.2, 2.0), Vec3(0, 0, -0.2))};
  // Sanitizer builds (unoptimised, instrumented) check fewer poses to stay within CI time.
#if defined(__SANITIZE_ADDRESS__)
  const std::vector<std::size_t> pose_ids = {0, 4};
#else
  const std::vector<std::size_t> pose_ids = {0, 1, 2, 3, 4, 5};
#endif
  for (double res : {0.04, 0.02}) {
    for (int variant = 0; variant < 7; ++variant) {
      // Variants 3 and 4: sparse blocks, without and with max range. Variants 5 and 6: OctoMap's
      // discretize (computeDiscreteUpdate) on both sides, dense, then sparse with max range.
      const bool max_range = variant == 1 || variant == 4 || variant == 6;
      MapConfig c = cfg(variant == 3 || variant == 4 || variant == 6 ? "fast_sparse" : "fast", res);
      if (max_range) c.max_range_m = 1.1;
      c.discretize = variant >= 5;
      // Variant 2: the SSE2 two-lane walk instead of the AVX2 one (chosen when the map is made).
      if (variant == 2) ::setenv("NBV_MAP_NO_AVX2", "1", 1);
      auto fast = makeOccupancyMap(c, kVolume);
      ::unsetenv("NBV_MAP_NO_AVX2");
      c.backend = "octomap";
      auto ref = makeOccupancyMap(c, kVolume);
      Rng rng(42);
      for (std::size_t pi : pose_ids) {
        const Isometry3& T = poses[pi];
        const PointCloud pc = renderBoxes(T, scene, 160, 120, 3.5, &rng);
        fast->integrate(pc);
        ref->integrate(pc);
      }
      const Agreement ag = compare(*fast, *ref);
      EXPECT_EQ(ag.state, 1.0) << "res " << res << " variant " << variant;
      EXPECT_EQ(ag.log_odds, 1.0) << "res " << res << " variant " << variant;
      EXPECT_EQ(ag.occupied_mismatch, 0u);
      EXPECT_GT(fast->stats().occupied, 50u);
    }
  }
}

/// renderBoxes, plus a no-return end at `range` along every pixel ray that hits nothing within
/// it (what a sensor with clear_to_max_range would send).
PointCloud renderWithNoReturn(const Isometry3& T, const std::vector<Aabb>& boxes, int w, int h, double range,
                              Rng* rng) {
  PointCloud pc = renderBoxes(T, boxes, w, h, range, rng);
  const double fx = 0.5 * w / std::tan(0.5 * 58.0 * M_PI / 180.0), fy = 0.5 * h / std::tan(0.5 * 45.0 * M_PI / 180.0);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const Vec3 d = (T.linear() * Vec3((u + 0.5 - 0.5 * w) / fx, (v + 0.5 - 0.5 * h) / fy, 1.0)).normalized();
      double t = std::numeric_limits<double>::infinity();
      for (const Aabb& b : boxes) t = std::min(t, test::rayBox(pc.origin_W, d, b));
      if (t > range) pc.no_return_W.push_back((pc.origin_W + range * d).cast<float>());
    }
  return pc;
}

// Scans whose walls lie beyond the filter volume ([-1, 1]^3), with no-return rays: the fast map
// equals octomap::OcTree (computeUpdate / computeDiscreteUpdate plus computeRayKeys on the cut
// free-only rays) voxel for voxel, state and log-odds, in every storage, walk and discretize
// variant, with and without max range, and under far_points: drop.
TEST(MapAgreement, FastEqualsOctomapWithFarPointsAndNoReturnRays) {
  const std::vector<Aabb> scene = {kBox, Aabb{Vec3(1.3, -3, -3), Vec3(1.4, 3, 3)},     // wall beyond +x
                                   Aabb{Vec3(-3, 1.6, -3), Vec3(3, 1.7, 3)},           // wall beyond +y
                                   Aabb{Vec3(-0.99, -0.99, -0.99), Vec3(0.99, 0.99, -0.45)},
                                   Aabb{Vec3(-0.3, 0.2, -0.45), Vec3(-0.1, 0.4, 0.05)}};
  const std::vector<Isometry3> poses = {lookAt(Vec3(-0.9, 0.05, 0.3), Vec3(0, 0, 0)),
                                        lookAt(Vec3(-0.6, -0.8, 0.5), Vec3(0, 0.1, 0)),
                                        lookAt(Vec3(0.6, -0.7, 0.5), Vec3(0.3, 0.3, -0.1)),
                                        // outside the filter volume: rays enter it from beyond
                                        lookAt(Vec3(-2.6, 0.3, 0.4), Vec3(0, 0, 0))};
  for (double res : {0.04, 0.02}) {
    for (int variant = 0; variant < 6; ++variant) {
      // 0 dense; 1 sparse with max range; 2 discretize; 3 discretize, sparse, max range;
      // 4 the SSE2 walk; 5 discretize under far_points: drop.
      const bool max_range = variant == 1 || variant == 3;
      MapConfig c = cfg(variant == 1 || variant == 3 ? "fast_sparse" : "fast", res);
      if (max_range) c.max_range_m = 1.6;
      c.discretize = variant == 2 || variant == 3 || variant == 5;
      if (variant == 5) c.far_points = "drop";
      if (variant == 4) ::setenv("NBV_MAP_NO_AVX2", "1", 1);
      auto fast = makeOccupancyMap(c, kVolume);
      ::unsetenv("NBV_MAP_NO_AVX2");
      c.backend = "octomap";
      auto ref = makeOccupancyMap(c, kVolume);
      Rng rng(42);
      std::size_t carved = 0, no_return = 0;
      for (const Isometry3& T : poses) {
        const PointCloud pc = renderWithNoReturn(T, scene, 160, 120, 3.0, &rng);
        const IntegrationStats sf = fast->integrate(pc), sr = ref->integrate(pc);
        EXPECT_EQ(sf.far_points_carved, sr.far_points_carved);
        EXPECT_EQ(sf.dropped_outside_filter, sr.dropped_outside_filter);
        carved += sf.far_points_carved;
        no_return += sf.no_return_used;
      }
      const std::string what = "res " + std::to_string(res) + " variant " + std::to_string(variant);
      if (variant == 5) EXPECT_EQ(carved, 0u) << what;
      else EXPECT_GT(carved, 1000u) << what;
      EXPECT_GT(no_return, 1000u) << what;
      const Agreement ag = compare(*fast, *ref);
      EXPECT_EQ(ag.state, 1.0) << what;
      EXPECT_EQ(ag.log_odds, 1.0) << what;
      EXPECT_EQ(ag.occupied_mismatch, 0u) << what;
      // The whole filter grid too: the free-only rays end at its boundary.
      const VoxelGrid& g = fast->filterGrid();
      std::size_t diff = 0;
      for (std::size_t i = 0; i < g.count(); ++i) diff += fast->logOdds(g.fromLinear(i)) != ref->logOdds(g.fromLinear(i));
      EXPECT_EQ(diff, 0u) << what;
      EXPECT_GT(fast->stats().occupied, 50u);
    }
  }
}

// discretize is a different integration, not a relabelled one: the same occupied voxels (the
// endpoint keys), fewer rays, so some voxels one ray per point carves stay unknown or differ.
TEST(MapAgreement, DiscretizeKeepsTheEndpointsAndCastsFewerRays) {
  const std::vector<Aabb> scene = {kBox, kWall, Aabb{Vec3(-0.99, -0.99, -0.99), Vec3(0.99, 0.99, -0.45)}};
  const Isometry3 T = lookAt(Vec3(-0.9, 0.05, 0.3), Vec3(0, 0, 0));
  Rng rng(7);
  // Full camera resolution: several points per endpoint voxel, as a real frame has.
  const PointCloud pc = renderBoxes(T, scene, 640, 480, 3.5, &rng);
  MapConfig c = cfg("fast", 0.04);
  c.discretize = false;
  auto exact = makeOccupancyMap(c, kVolume);
  c.discretize = true;
  auto disc = makeOccupancyMap(c, kVolume);
  exact->integrate(pc);
  disc->integrate(pc);
  const Agreement ag = compare(*disc, *exact);
  EXPECT_EQ(ag.occupied_mismatch, 0u);
  EXPECT_EQ(disc->stats().occupied, exact->stats().occupied);
  EXPECT_LT(ag.state, 1.0);
  EXPECT_GT(ag.state, 0.9);
}

TEST(MapClusters, TwoBlobsGiveTwoClustersWithTheirCentroids) {
  VoxelGrid g;
  g.resolution_m = 0.1;
  g.min_index = VoxelIndex(0, 0, 0);
  g.dims = VoxelIndex(20, 10, 10);
  std::vector<VoxelIndex> unknown;
  for (int z = 1; z <= 3; ++z)
    for (int y = 1; y <= 3; ++y)
      for (int x = 1; x <= 3; ++x) unknown.emplace_back(x, y, z);  // 27 voxels around (2,2,2)
  for (int z = 5; z <= 6; ++z)
    for (int y = 5; y <= 6; ++y)
      for (int x = 10; x <= 13; ++x) unknown.emplace_back(x, y, z);  // 16 voxels
  unknown.emplace_back(16, 6, 6);  // 3 voxels from the second blob: a third cluster
  const auto clusters = clusterUnknown(unknown, g);
  ASSERT_EQ(clusters.size(), 3u);
  EXPECT_EQ(clusters[0].size(), 27u);
  EXPECT_EQ(clusters[1].size(), 16u);
  EXPECT_EQ(clusters[2].size(), 1u);
  EXPECT_TRUE(clusters[0].centroid_W.isApprox(Vec3(0.25, 0.25, 0.25), 1e-9));
  EXPECT_TRUE(clusters[1].centroid_W.isApprox(Vec3(1.2, 0.6, 0.6), 1e-9));
  EXPECT_NEAR(clusters[1].volume_m3, 16 * 0.001, 1e-12);
  // A gap of exactly one voxel (centres 2 apart) still connects (2 <= 2.05).
  unknown.emplace_back(15, 6, 6);
  EXPECT_EQ(clusterUnknown(unknown, g).size(), 2u);
  // Order does not depend on input order.
  std::reverse(unknown.begin(), unknown.end());
  const auto again = clusterUnknown(unknown, g);
  EXPECT_EQ(again[0].voxels.front(), VoxelIndex(1, 1, 1));
}

/// Writes a .ot (or .bt) file in which every voxel of `grid` is free except those for which
/// `unknown(v)` holds, using OctoMap directly (the reference writer).
std::string writeKnownExcept(const VoxelGrid& grid, const std::function<bool(const VoxelIndex&)>& unknown,
                             const std::string& name) {
  octomap::OcTree t(grid.resolution_m);
  for (std::size_t i = 0; i < grid.count(); ++i) {
    const VoxelIndex v = grid.fromLinear(i);
    if (unknown(v)) continue;
    t.updateNode(octomap::OcTreeKey(v.x() + 32768, v.y() + 32768, v.z() + 32768), false);
  }
  const std::string path = tmpPath(name);
  if (name.substr(name.size() - 2) == "bt") t.writeBinary(path);
  else t.write(path);
  return path;
}

TEST(MapClusters, MatchesNaiveFloodFillOverCentres) {
  // The paper's procedure literally: grow clusters while some unknown centre is within
  // 2.05 * resolution, O(n^2) over random voxel sets.
  VoxelGrid g;
  g.resolution_m = 0.05;
  g.min_index = VoxelIndex(-3, 2, 0);
  g.dims = VoxelIndex(14, 9, 7);
  for (double density : {0.05, 0.15, 0.4}) {
    Rng rng(static_cast<std::uint64_t>(density * 1000));
    std::vector<VoxelIndex> unknown;
    for (std::size_t i = 0; i < g.count(); ++i)
      if (rng.uniform() < density) unknown.push_back(g.fromLinear(i));
    std::vector<int> label(unknown.size(), -1);
    std::vector<std::vector<VoxelIndex>> naive;
    for (std::size_t s = 0; s < unknown.size(); ++s) {
      if (label[s] >= 0) continue;
      const int id = static_cast<int>(naive.size());
      naive.emplace_back();
      std::vector<std::size_t> q{s};
      label[s] = id;
      for (std::size_t k = 0; k < q.size(); ++k) {
        naive[id].push_back(unknown[q[k]]);
        for (std::size_t j = 0; j < unknown.size(); ++j)
          if (label[j] < 0 && (g.center(unknown[j]) - g.center(unknown[q[k]])).norm() <= 2.05 * g.resolution_m) {
            label[j] = id;
            q.push_back(j);
          }
      }
    }
    auto ours = clusterUnknown(unknown, g);
    ASSERT_EQ(ours.size(), naive.size()) << density;
    auto key = [&](std::vector<VoxelIndex> v) {
      std::vector<std::size_t> l;
      for (const auto& x : v) l.push_back(g.linear(x));
      std::sort(l.begin(), l.end());
      return l;
    };
    std::vector<std::vector<std::size_t>> a, b;
    for (const auto& c : ours) a.push_back(key(c.voxels));
    for (const auto& c : naive) b.push_back(key(c));
    // Expected order: size descending, then smallest linear index.
    std::sort(b.begin(), b.end(), [](const auto& x, const auto& y) {
      return x.size() != y.size() ? x.size() > y.size() : x.front() < y.front();
    });
    EXPECT_EQ(a, b) << density;
    for (std::size_t c = 0; c < ours.size(); ++c) {
      Vec3 sum = Vec3::Zero();
      for (const auto& v : ours[c].voxels) sum += g.center(v);
      EXPECT_TRUE(ours[c].centroid_W.isApprox(sum / double(ours[c].size()), 1e-9));
    }
  }
}

TEST(MapClusters, ThreeCubeInKnownSpaceGivesOneInnerAnd26Outer) {
  for (const std::string backend : {"fast", "fast_sparse", "octomap"}) {
    MapConfig c = cfg(backend, 0.1);
    const Aabb vol{Vec3(0, 0, 0), Vec3(1, 1, 1)};
    auto probe = makeOccupancyMap(c, vol);
    auto in_cube = [](const VoxelIndex& v) { return (v.array() >= 4).all() && (v.array() <= 6).all(); };
    const std::string path = writeKnownExcept(probe->filterGrid(), in_cube, "cube.ot");
    auto m = loadOccupancyMap(path, c, vol);
    std::remove(path.c_str());
    const auto unknown = m->unknownVoxels();
    ASSERT_EQ(unknown.size(), 27u) << backend;
    const InnerOuterVolume io = computeInnerOuter(*m);
    EXPECT_EQ(io.inner, 1u) << backend;
    EXPECT_EQ(io.outer, 26u) << backend;
    EXPECT_NEAR(io.inner_m3, 0.001, 1e-12);
    EXPECT_NEAR(io.outer_m3, 0.026, 1e-12);
    const auto clusters = clusterUnknown(unknown, m->explorationGrid());
    ASSERT_EQ(clusters.size(), 1u);
    EXPECT_TRUE(clusters[0].centroid_W.isApprox(Vec3(0.55, 0.55, 0.55), 1e-9));
  }
}

TEST(MapClusters, UnknownBeyondTheExplorationGridCountsAsUnknown) {
  // An unknown slab on the exploration volume's face continues into the filter volume: its face
  // voxels have unknown neighbours outside the exploration grid and can be inner.
  MapConfig c = cfg("fast", 0.1);
  const Aabb vol{Vec3(0, 0, 0), Vec3(1, 1, 1)};
  auto probe = makeOccupancyMap(c, vol);
  auto slab = [](const VoxelIndex& v) { return v.x() <= 0 && v.y() >= 3 && v.y() <= 5 && v.z() >= 3 && v.z() <= 5; };
  const std::string path = writeKnownExcept(probe->filterGrid(), slab, "slab.bt");
  auto m = loadOccupancyMap(path, c, vol);
  std::remove(path.c_str());
  ASSERT_EQ(m->unknownVoxels().size(), 9u);  // x = 0 layer of the slab
  const InnerOuterVolume io = computeInnerOuter(*m);
  EXPECT_EQ(io.inner, 0u);  // x = 1 neighbour is known for all of them
  EXPECT_EQ(io.outer, 9u);
  EXPECT_EQ(m->state(VoxelIndex(-1, 4, 4)), VoxelState::Unknown);
  EXPECT_EQ(m->state(VoxelIndex(-1, 0, 0)), VoxelState::Free);
}

std::string readAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}
void writeAll(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
}

class BadFiles : public ::testing::TestWithParam<std::string> {};

// A file that is fine but cannot become a map of the asked volume (a resolution too coarse for it)
// is refused naming the file as well as the key: the map's own refusal knows no file.
TEST(MapFiles, ARefusalOfTheMapItWouldBecomeNamesTheFile) {
  const MapConfig c = cfg("fast", 0.5);
  const std::string file = tmpPath("coarse.bt");
  makeOccupancyMap(c, Aabb{Vec3(0, 0, 0), Vec3(2, 2, 2)})->save(file);
  try {
    loadOccupancyMap(file, c, Aabb{Vec3(0.1, 0.1, 0.1), Vec3(0.2, 0.2, 0.2)});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind(file + ": ", 0), 0u) << m;
    EXPECT_NE(m.find("map.resolution_m: 0.5 m is too coarse"), std::string::npos) << m;
  }
  std::remove(file.c_str());
}

TEST_P(BadFiles, AreRejectedBeforeOctomapParsesThem) {
  const std::string ext = GetParam();
  const bool bt = ext == "bt";
  MapConfig c = cfg("fast", 0.04);
  auto m = makeOccupancyMap(c, kVolume);
  m->integrate(renderBoxes(lookAt(Vec3(-0.9, 0, 0), Vec3(0, 0, 0)), {kBox, kWall}));
  const std::string good = tmpPath("good." + ext);
  m->save(good);
  const std::string bytes = readAll(good);
  ASSERT_NO_THROW(loadOccupancyMap(good, c, kVolume));
  const std::string header = std::string(bt ? "# Octomap OcTree binary file" : "# Octomap OcTree file") +
                             "\nid OcTree\nsize 1000000\nres 0.04\ndata\n";
  std::string deep = header;
  // Every node says "has children": the chain nests far deeper than 16 levels.
  if (bt) {
    deep += std::string(1 << 20, '\xff');
  } else {
    const float zero = 0.0f;
    for (int i = 0; i < (1 << 20) / 5; ++i) {
      deep.append(reinterpret_cast<const char*>(&zero), 4);
      deep.push_back('\x01');
    }
  }
  const auto data_at = bytes.find("data\n") + 5;
  std::string wrong_id = bytes;
  wrong_id.replace(wrong_id.find("id OcTree"), 9, "id ColorOcTree");
  std::string wrong_size = bytes;
  {
    const auto p = wrong_size.find("size ") + 5;
    wrong_size.insert(p, "1");
  }
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"empty", ""},
      {"garbage", "this is not an octree\n\x01\x02\x03"},
      {"header only", bytes.substr(0, data_at)},
      {"truncated", bytes.substr(0, bytes.size() - 7)},
      {"truncated half", bytes.substr(0, data_at + (bytes.size() - data_at) / 2)},
      {"trailing garbage", bytes + "garbage"},
      {"wrong id", wrong_id},
      {"wrong size", wrong_size},
      {"deep nesting", deep},
  };
  for (const auto& [name, content] : cases) {
    const std::string path = tmpPath("bad_" + std::to_string(&name - &cases[0].first) + "." + ext);
    writeAll(path, content);
    try {
      loadOccupancyMap(path, c, kVolume);
      ADD_FAILURE() << name << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << name << ": " << e.what();
    }
    std::remove(path.c_str());
  }
  // Resolution must equal the config's.
  EXPECT_THROW(loadOccupancyMap(good, cfg("fast", 0.02), kVolume), InputError);
  EXPECT_THROW(loadOccupancyMap(tmpPath("missing." + ext), c, kVolume), InputError);
  EXPECT_THROW(m->save(tmpPath("x.pcd")), InputError);
  std::remove(good.c_str());
}

INSTANTIATE_TEST_SUITE_P(Map, BadFiles, ::testing::Values("bt", "ot"));

TEST(MapConfig, LoadAndValidate) {
  const auto r = YamlReader::fromString(
      "backend: octomap\nresolution_m: 0.02\nfilter_scale: 1.5\nprob_hit: 0.8\nprob_miss: 0.3\n"
      "clamp_min: 0.12\nclamp_max: 0.97\noccupancy_threshold: 0.6\nmax_range_m: 2.5\n"
      "absurd_range_m: 50\nthreads: 2\n",
      "map.yaml");
  const MapConfig c = loadMapConfig(r);
  EXPECT_EQ(c.backend, "octomap");
  EXPECT_DOUBLE_EQ(c.resolution_m, 0.02);
  EXPECT_DOUBLE_EQ(c.filter_scale, 1.5);
  EXPECT_DOUBLE_EQ(c.prob_hit, 0.8);
  EXPECT_DOUBLE_EQ(c.prob_miss, 0.3);
  EXPECT_DOUBLE_EQ(c.clamp_min, 0.12);
  EXPECT_DOUBLE_EQ(c.clamp_max, 0.97);
  EXPECT_DOUBLE_EQ(c.occupancy_threshold, 0.6);
  ASSERT_TRUE(c.max_range_m.has_value());
  EXPECT_DOUBLE_EQ(*c.max_range_m, 2.5);
  EXPECT_DOUBLE_EQ(c.absurd_range_m, 50);
  EXPECT_EQ(c.threads, 2u);
  const MapConfig d = loadMapConfig(YamlReader::fromString("{}", "empty.yaml"));
  EXPECT_EQ(d.backend, "fast");
  EXPECT_DOUBLE_EQ(d.filter_scale, 2.0);
  EXPECT_FALSE(d.max_range_m.has_value());
  for (const char* bad : {"resolutoin_m: 0.04", "backend: voxblox", "prob_hit: 0.4", "prob_miss: 0.6",
                          "clamp_min: 0.9\nclamp_max: 0.5", "filter_scale: 0.5", "resolution_m: -1",
                          "max_range_m: 0", "resolution_m: .nan"}) {
    EXPECT_THROW(loadMapConfig(YamlReader::fromString(bad, "bad.yaml")), InputError) << bad;
  }
  EXPECT_THROW(makeOccupancyMap(MapConfig{}, Aabb{Vec3(0, 0, 0), Vec3(0, 1, 1)}), InputError);
}

TEST(MapPly, ExportsOccupiedCentres) {
  auto m = makeOccupancyMap(cfg("fast"), kVolume);
  m->integrate(renderBoxes(lookAt(Vec3(-0.9, 0, 0), Vec3(0, 0, 0)), {kBox, kWall}));
  const std::string path = tmpPath("occ.ply");
  m->exportOccupiedPly(path);
  const auto pts = readPlyPoints(path);
  std::remove(path.c_str());
  std::size_t occ = 0;
  for (std::size_t i = 0; i < m->filterGrid().count(); ++i) occ += m->denseFilterStates()[i] == VoxelState::Occupied;
  EXPECT_EQ(pts.size(), occ);
  ASSERT_FALSE(pts.empty());
  EXPECT_EQ(m->stateAt(pts.front().cast<double>()), VoxelState::Occupied);
}

// `nbv bench map`'s walk_steps rows count what an integration walks: one ray per point (per
// endpoint key with discretize) and one per far point under carve, each with its DDA keys. From a
// voxel centre, a point 10 voxels along +x gives 10 keys (the end key is the endpoint's), and a
// far point along +y frees every voxel from the origin's to the filter grid's last.
TEST(MapBench, WalkStepsCountTheRaysAndKeysOfThePointsAndOfTheFarPoints) {
  const Aabb volume{Vec3(0, 0, 0), Vec3(0.8, 0.8, 0.8)};
  MapConfig c;
  c.resolution_m = 0.04;
  const VoxelGrid fg = makeOccupancyMap(c, volume)->filterGrid();
  PointCloud pc;
  pc.origin_W = Vec3(0.42, 0.42, 0.42);  // the centre of voxel (10, 10, 10)
  pc.points_W = {Vec3f(0.82f, 0.42f, 0.42f), Vec3f(0.82f, 0.42f, 0.42f), Vec3f(0.42f, 5.42f, 0.42f)};
  MapBenchOptions o;
  o.resolutions_m = {0.04};
  o.repeat = 1;
  o.threads = 1;
  const std::size_t far_keys = static_cast<std::size_t>(fg.min_index.y() + fg.dims.y() - 1 - 10 + 1);
  std::map<std::string, std::pair<std::size_t, std::size_t>> expected = {
      {"point_rays", {2, 20}}, {"free_only_rays", {1, far_keys}},
      {"point_rays_discretize", {1, 10}}, {"free_only_rays_discretize", {1, far_keys}}};
  for (const MapBenchRow& r : runMapBenchmarks(pc, volume, o)) {
    if (r.case_name != "walk_steps") continue;
    ASSERT_TRUE(expected.count(r.impl)) << r.impl;
    EXPECT_EQ(r.rays, expected[r.impl].first) << r.impl;
    EXPECT_EQ(r.keys, expected[r.impl].second) << r.impl;
    expected.erase(r.impl);
  }
  EXPECT_TRUE(expected.empty()) << expected.size() << " walk_steps rows missing";
}

}  // namespace
}  // namespace nbv::map

// The view cover: the greedy set cover and its lower bound on hand-built instances whose answers
// are worked out by hand, the lazy greedy against the plain one, and a scene's cover against its
// oracle (the views' sets together are exactly the observable voxels).
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "nbv/simulation/run_config.hpp"
#include "nbv/simulation/sim_world.hpp"
#include "nbv/simulation/view_cover.hpp"

namespace nbv::simulation {
namespace {

TEST(ViewCover, GreedyTakesTheLargestGainFirstAndTheBoundCountsTheLargestSets) {
  // Start {0}; A adds 5, then C adds 4: all 10 after two views. Gains 5, 4, 3, 2: two are needed.
  const std::vector<VoxelSet> views = {{1, 2, 3, 4, 5}, {5, 6, 7}, {6, 7, 8, 9}, {1, 2}};
  const ViewCover all = greedyViewCover(views, {0}, 10, 1.0);
  EXPECT_DOUBLE_EQ(all.start_fraction, 0.1);
  EXPECT_EQ(all.chosen, (std::vector<std::size_t>{0, 2}));
  EXPECT_EQ(all.fraction, (std::vector<double>{0.6, 1.0}));
  EXPECT_EQ(all.greedy_views, 2);
  EXPECT_EQ(all.lower_bound, 2);
  const ViewCover half = greedyViewCover(views, {0}, 10, 0.5);
  EXPECT_EQ(half.greedy_views, 1);
  EXPECT_EQ(half.lower_bound, 1);
}

TEST(ViewCover, GreedyIsAnUpperBoundAndTheBoundALowerOne) {
  // The classic instance where greedy is not optimal: Z = {0,1,3,4} first, then X and Y for one
  // voxel each (3 views), while X and Y alone cover everything (2 views).
  const std::vector<VoxelSet> views = {{0, 1, 2}, {3, 4, 5}, {0, 1, 3, 4}};
  const ViewCover c = greedyViewCover(views, {}, 6, 1.0);
  EXPECT_EQ(c.chosen, (std::vector<std::size_t>{2, 0, 1}));
  EXPECT_EQ(c.greedy_views, 3);
  EXPECT_EQ(c.lower_bound, 2);
}

TEST(ViewCover, UnreachableTargetsAndTies) {
  const ViewCover none = greedyViewCover({{0, 1}, {1}}, {}, 4, 1.0);
  EXPECT_EQ(none.greedy_views, -1);
  EXPECT_EQ(none.lower_bound, -1);
  EXPECT_EQ(none.chosen, (std::vector<std::size_t>{0}));  // it still covers what it can
  // Equal gains: the lower index first.
  EXPECT_EQ(greedyViewCover({{2, 3}, {0, 1}}, {}, 4, 1.0).chosen, (std::vector<std::size_t>{0, 1}));
  EXPECT_THROW(greedyViewCover({{7}}, {}, 4, 1.0), std::logic_error);
}

TEST(ViewCover, LazyGreedyChoosesAsThePlainGreedyDoes) {
  std::mt19937 gen(7);
  for (int trial = 0; trial < 20; ++trial) {
    const std::size_t universe = 200;
    std::vector<VoxelSet> views(30);
    for (auto& s : views) {
      std::uniform_int_distribution<std::uint32_t> start(0, universe - 1), len(1, 40);
      const std::uint32_t a = start(gen), n = len(gen);
      for (std::uint32_t k = 0; k < n; ++k) s.push_back((a + 3 * k) % universe);
      std::sort(s.begin(), s.end());
      s.erase(std::unique(s.begin(), s.end()), s.end());
    }
    // The plain greedy: recount every view each round.
    std::vector<bool> covered(universe);
    std::vector<std::size_t> plain;
    for (;;) {
      std::size_t best = 0, best_gain = 0;
      for (std::size_t i = 0; i < views.size(); ++i) {
        std::size_t g = 0;
        for (auto v : views[i]) g += !covered[v];
        if (g > best_gain) best = i, best_gain = g;
      }
      if (best_gain == 0) break;
      for (auto v : views[best]) covered[v] = true;
      plain.push_back(best);
    }
    EXPECT_EQ(greedyViewCover(views, {}, universe, 1.0).chosen, plain) << "trial " << trial;
  }
}

TEST(ViewCover, ASceneIsCoveredByItsOraclePosesExactly) {
  RunConfig cfg = parseRunConfig("", "defaults");
  cfg.exploration.camera = sensor::CameraIntrinsics::fromFov(64, 48, 58.0, 45.0);
  cfg.exploration.map.resolution_m = 0.08;
  cfg.oracle.n_poses = 12;
  cfg.oracle.max_attempts = 2000;
  const SimWorld world("shelf_cabinet", cfg);
  const ViewCover c = sceneViewCover(world, 1.0);
  EXPECT_EQ(c.poses, 12u);
  EXPECT_GT(c.observable, 100u);
  // Every observable voxel is known to some pose's frame alone: the union is the oracle.
  ASSERT_GE(c.greedy_views, 1);
  EXPECT_DOUBLE_EQ(c.fraction.back(), 1.0);
  EXPECT_LE(c.lower_bound, c.greedy_views);
  EXPECT_GT(c.start_fraction, 0.0);
  EXPECT_LT(c.start_fraction, 1.0);
  for (std::size_t k = 1; k < c.fraction.size(); ++k) EXPECT_GT(c.fraction[k], c.fraction[k - 1]);
}

}  // namespace
}  // namespace nbv::simulation

// Agreement of the fast backend with octomap::OcTree on rendered clouds of the shelf_cabinet scene.
#include <gtest/gtest.h>

#include "nbv/map/occupancy_map.hpp"
#include "nbv/scene/ray_caster.hpp"
#include "nbv/scene/scene.hpp"
#include "nbv/sensor_sim/depth_renderer.hpp"
#include "../../common/synthetic_boxes.hpp"

namespace nbv::map {
namespace {

TEST(MapAgreementScene, FastEqualsOctomapOnShelfCabinet) {
  const scene::Scene sc = scene::loadScene("shelf_cabinet");
  const scene::RayCaster caster(sc);
  const sensor_sim::DepthRenderer renderer(caster, sensor::CameraIntrinsics::defaults(), sensor_sim::DepthNoise{});
  const Vec3 c = sc.exploration_volume.center();
  // Explicit camera poses around the volume, all inside the point-cloud filter volume.
  const std::vector<Isometry3> poses = {
      test::lookAt(Vec3(0.30, 0.17, 1.20), c), test::lookAt(Vec3(0.2, -1.1, 1.4), c),
      test::lookAt(Vec3(0.4, 1.2, 0.9), c + Vec3(0, 0, -0.2)), test::lookAt(Vec3(2.5, 0.6, 1.6), c),
      test::lookAt(Vec3(1.25, -1.5, 1.9), c + Vec3(0.1, 0.2, -0.3))};
  // Sanitizer builds (unoptimised, instrumented) check fewer poses to stay within CI time.
#if defined(__SANITIZE_ADDRESS__)
  const std::size_t n_poses = 2;
#else
  const std::size_t n_poses = poses.size();
#endif
  for (double res : {0.04, 0.02}) {
    for (const int variant : {0, 1, 2}) {
      // 0 dense, 1 sparse, 2 dense with OctoMap's discretize on both sides.
      const bool sparse = variant == 1;
      MapConfig cfg;
      cfg.resolution_m = res;
      cfg.backend = "fast";
      cfg.discretize = variant == 2;
      if (sparse) cfg.dense_budget_mb = 0;  // the same map in sparse blocks
      auto fast = makeOccupancyMap(cfg, sc.exploration_volume);
      ASSERT_EQ(fast->denseFilterStates() == nullptr, sparse);
      cfg.backend = "octomap";
      auto ref = makeOccupancyMap(cfg, sc.exploration_volume);
      Rng rng(2020);
      for (std::size_t pi = 0; pi < n_poses; ++pi) {
        const Isometry3& T = poses[pi];
        Rng r = rng.fork(static_cast<std::uint64_t>(&T - &poses[0]));
        const sensor_sim::Frame f = renderer.render(T, r);
        ASSERT_GT(f.cloud.size(), 1000u);
        fast->integrate(f.cloud);
        ref->integrate(f.cloud);
      }
      const VoxelGrid& g = fast->explorationGrid();
      std::size_t same = 0, same_lo = 0, occ_mm = 0;
      for (std::size_t i = 0; i < g.count(); ++i) {
        const VoxelState a = fast->explorationStates()[i], b = ref->explorationStates()[i];
        same += a == b;
        occ_mm += (a == VoxelState::Occupied) != (b == VoxelState::Occupied);
        same_lo += fast->logOdds(g.fromLinear(i)) == ref->logOdds(g.fromLinear(i));
      }
      const double frac = double(same) / double(g.count());
      std::printf("[agreement] res %.2f m%s: states %.7f, log-odds %.7f, occupied mismatches %zu of %zu voxels\n",
                  res, sparse ? " (sparse)" : cfg.discretize ? " (discretize)" : "", frac, double(same_lo) / double(g.count()), occ_mm, g.count());
      EXPECT_GE(frac, 0.999);
      EXPECT_EQ(occ_mm, 0u);
      EXPECT_GT(fast->stats().occupied, 100u);
      EXPECT_GT(fast->stats().free, 1000u);
    }
  }
}

}  // namespace
}  // namespace nbv::map

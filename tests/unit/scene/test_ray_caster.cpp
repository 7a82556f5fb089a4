#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <thread>

#include "nbv/core/rng.hpp"
#include "nbv/scene/ray_caster.hpp"

using namespace nbv;
using namespace nbv::scene;
namespace fs = std::filesystem;

namespace {

Scene sceneFromYaml(const std::string& primitives) {
  const fs::path dir = fs::temp_directory_path() /
                       ("nbv_rc_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
  fs::create_directories(dir);
  const fs::path f = dir / "s.yaml";
  std::ofstream(f) << "robot: {file: " NBV_SOURCE_DIR "/robots/ur10e.yaml, start_joints: [0,0,0,0,0,0]}\n"
                   << "exploration_volume: {min: [-1, -1, -1], max: [1, 1, 1]}\nprimitives:\n"
                   << primitives;
  Scene s = loadScene(f.string());
  fs::remove_all(dir);
  return s;
}

}  // namespace

TEST(RayCaster, HitsABoxFaceAtTheExactDistance) {
  const RayCaster rc(sceneFromYaml("  - {type: box, size_m: [1, 1, 1], position: [3, 0, 0]}\n"));
  const auto t = rc.castRay(Vec3::Zero(), Vec3::UnitX(), 0.0, 10.0);
  ASSERT_TRUE(t.has_value());
  EXPECT_NEAR(*t, 2.5, 1e-5);
  EXPECT_FALSE(rc.castRay(Vec3::Zero(), -Vec3::UnitX(), 0.0, 10.0).has_value());
  EXPECT_FALSE(rc.castRay(Vec3::Zero(), Vec3::UnitX(), 0.0, 2.4).has_value());  // beyond t_max
  EXPECT_TRUE(rc.segmentHits(Vec3::Zero(), Vec3(2.6, 0, 0)));
  EXPECT_FALSE(rc.segmentHits(Vec3::Zero(), Vec3(2.4, 0, 0)));
  EXPECT_FALSE(rc.segmentHits(Vec3(0, 2, 0), Vec3(5, 2, 0)));
}

TEST(RayCaster, BatchedRaysMatchSingleRaysForAnyThreadCount) {
  const RayCaster rc(sceneFromYaml("  - {type: sphere, radius_m: 0.5, position: [2, 0, 0]}\n"
                                   "  - {type: cylinder, radius_m: 0.2, height_m: 1, position: [1, 0.6, 0]}\n"));
  Rng rng(7);
  std::vector<Vec3f> dirs;
  for (int i = 0; i < 1000; ++i) {  // not a multiple of the packet size on purpose
    Vec3 d = Vec3(1, rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5)).normalized();
    dirs.push_back(d.cast<float>());
  }
  std::vector<float> t1, t2;
  rc.castRays(Vec3::Zero(), dirs, 0.0, 10.0, t1, 1);
  rc.castRays(Vec3::Zero(), dirs, 0.0, 10.0, t2, 2);
  ASSERT_EQ(t1.size(), dirs.size());
  int hits = 0;
  for (std::size_t i = 0; i < dirs.size(); ++i) {
    EXPECT_EQ(t1[i], t2[i]);
    const auto t = rc.castRay(Vec3::Zero(), dirs[i].cast<double>(), 0.0, 10.0);
    if (t) {
      ++hits;
      EXPECT_NEAR(t1[i], *t, 1e-4);
    } else {
      EXPECT_TRUE(std::isinf(t1[i]));
    }
  }
  EXPECT_GT(hits, 100);
  EXPECT_LT(hits, 1000);
}

TEST(RayCaster, OpenBoxIsOpenAtTheTopOnly) {
  // Outer 1 x 1 x 1 centred at the origin, walls 0.1, floor 0.2: inner floor at z = -0.3.
  const RayCaster rc(sceneFromYaml(
      "  - {type: open_box, size_m: [1, 1, 1], wall_thickness_m: 0.1, bottom_thickness_m: 0.2}\n"));
  const auto down = rc.castRay(Vec3(0, 0, 2), -Vec3::UnitZ(), 0.0, 10.0);
  ASSERT_TRUE(down);
  EXPECT_NEAR(*down, 2.3, 1e-5);
  const auto side = rc.castRay(Vec3(-2, 0, 0), Vec3::UnitX(), 0.0, 10.0);
  ASSERT_TRUE(side);
  EXPECT_NEAR(*side, 1.5, 1e-5);
  // From inside, the wall's inner face is 0.4 away.
  const auto inside = rc.castRay(Vec3(0, 0, 0), Vec3::UnitY(), 0.0, 10.0);
  ASSERT_TRUE(inside);
  EXPECT_NEAR(*inside, 0.4, 1e-5);
  // From inside looking up: nothing (open top).
  EXPECT_FALSE(rc.castRay(Vec3(0, 0, 0), Vec3::UnitZ(), 0.0, 10.0));
}

TEST(RayCaster, OpenPrismIsHollowAndWalled) {
  // Right triangle legs 1 m, walls 0.05, 2 m tall from z = 0 (frame at mid-height), no floor.
  const RayCaster rc(sceneFromYaml("  - {type: open_prism, base_m: [[0, 0], [1, 0], [0, 1]], height_m: 2, "
                                   "wall_thickness_m: 0.05, position: [0, 0, 1]}\n"));
  // A ray down into the hollow goes through to below the prism (no floor).
  EXPECT_FALSE(rc.castRay(Vec3(0.2, 0.2, 3), -Vec3::UnitZ(), 0.0, 10.0));
  // A ray down onto a wall top hits the rim at z = 2.
  const auto rim = rc.castRay(Vec3(0.5, 0.02, 3), -Vec3::UnitZ(), 0.0, 10.0);
  ASSERT_TRUE(rim);
  EXPECT_NEAR(*rim, 1.0, 1e-5);
  // From inside, towards -y: the inner face of the y = 0 wall is at y = 0.05.
  const auto in = rc.castRay(Vec3(0.2, 0.2, 1), -Vec3::UnitY(), 0.0, 10.0);
  ASSERT_TRUE(in);
  EXPECT_NEAR(*in, 0.15, 1e-5);
  // From outside at -y, the outer face at y = 0.
  const auto out = rc.castRay(Vec3(0.2, -1, 1), Vec3::UnitY(), 0.0, 10.0);
  ASSERT_TRUE(out);
  EXPECT_NEAR(*out, 1.0, 1e-5);
}

TEST(RayCaster, ConcurrentQueriesAgree) {
  const RayCaster rc(sceneFromYaml("  - {type: cone, radius_m: 0.5, height_m: 1, position: [2, 0, 0]}\n"));
  const auto ref = rc.castRay(Vec3::Zero(), Vec3::UnitX(), 0.0, 10.0);
  ASSERT_TRUE(ref);
  EXPECT_NEAR(*ref, 1.75, 1e-5);  // the cone's mid-height radius is 0.25
  std::vector<std::thread> pool;
  std::vector<int> bad(4, 0);
  for (int k = 0; k < 4; ++k)
    pool.emplace_back([&, k] {
      for (int i = 0; i < 2000; ++i) {
        const auto t = rc.castRay(Vec3::Zero(), Vec3::UnitX(), 0.0, 10.0);
        if (!t || *t != *ref) ++bad[k];
      }
    });
  for (auto& t : pool) t.join();
  for (int b : bad) EXPECT_EQ(b, 0);
}

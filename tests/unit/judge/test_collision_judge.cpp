// CollisionJudge against a synthetic scene, and its agreement with the map-based checker.
#include <gtest/gtest.h>

#include "../planning/planning_test_util.hpp"
#include "nbv/judge/collision_judge.hpp"
#include "nbv/planning/collision_checker.hpp"
#include "nbv/robot_meshes/robot_meshes.hpp"

namespace nbv::judge {
namespace {

using test::q6;

const VectorX kThrough = q6(0.0, -1.2, 1.3, -1.6, -1.5708, 0.0);
const VectorX kAway = q6(3.14159, -1.2, 1.3, -1.6, -1.5708, 0.0);

scene::Scene boxScene(const robot::RobotModel& robot, Vec3* center, Vec3* size) {
  scene::Scene sc;
  sc.name = "judge_box";
  *center = robot.flangePose(kThrough).translation();
  *size = Vec3(0.3, 0.3, 0.3);
  sc.meshes.push_back(test::boxMesh("box", *center, *size));
  sc.exploration_volume = Aabb{*center - Vec3::Constant(0.45), *center + Vec3::Constant(0.45)};
  return sc;
}

TEST(CollisionJudge, ArmThroughBoxCollidesArmAwayDoesNot) {
  const robot::RobotModel robot = test::loadUr10e();
  Vec3 c, s;
  const scene::Scene sc = boxScene(robot, &c, &s);
  const CollisionJudge judge(sc, robot);
  EXPECT_TRUE(judge.collides(kThrough));
  const auto link = judge.collidingLink(kThrough);
  ASSERT_TRUE(link.has_value());
  EXPECT_NE(std::find(robot.linkNames().begin(), robot.linkNames().end(), *link), robot.linkNames().end());
  const auto contact = judge.firstContact(kThrough);
  ASSERT_TRUE(contact.has_value());
  EXPECT_EQ(contact->second, "box");

  EXPECT_FALSE(judge.collides(kAway));
  EXPECT_FALSE(judge.collidingLink(kAway).has_value());
  EXPECT_THROW(judge.collides(VectorX::Zero(2)), std::invalid_argument);
}

TEST(CollisionJudge, PaddingReachesANearbyBox) {
  const robot::RobotModel robot = test::loadUr10e();
  // A thin plate 5 cm above the camera body's top: clear without padding, hit with 6 cm.
  const Vec3 p = robot.flangePose(kThrough).translation();
  const auto shapes = test::placedShapes(robot, kThrough, 0.0);
  double top = -1e9;
  for (const auto& sh : shapes) top = std::max(top, sh.aabb_max.z());
  scene::Scene sc;
  sc.meshes.push_back(test::boxMesh("plate", Vec3(p.x(), p.y(), top + 0.05 + 0.005), Vec3(2.0, 2.0, 0.01)));
  EXPECT_FALSE(CollisionJudge(sc, robot, 0.0).collides(kThrough));
  EXPECT_TRUE(CollisionJudge(sc, robot, 0.06).collides(kThrough));
  EXPECT_THROW(CollisionJudge(sc, robot, -1.0), InputError);
}

// A link whose URDF gives a mesh is judged by the mesh, not by the planner's capsule cover: a small
// box just beyond the flat end of the FR3's link-7 cylinder lies inside the cover (the capsule's cap)
// and outside the mesh. With a padding the padded cover stands in for the mesh and finds it.
TEST(CollisionJudge, MeshLinksAreJudgedByTheirMeshes) {
  robot_meshes::install();
  const robot::RobotModel robot(robot::loadRobotConfig(std::string(NBV_SOURCE_DIR) + "/robots/fr3.yaml"),
                                Isometry3::Identity());
  VectorX q(7);
  q << -0.027974, -0.761133, 0.008856, -1.699203, 0.023736, 1.985190, 1.555747;
  const auto& names = robot.linkNames();
  const std::size_t link7 = static_cast<std::size_t>(std::find(names.begin(), names.end(), "fr3_link7") - names.begin());
  ASSERT_LT(link7, names.size());
  const Vec3 beyond_end = robot.linkPoses(q)[link7] * Vec3(0, 0, -0.062);  // the mesh ends at z = -0.04
  scene::Scene sc;
  sc.meshes.push_back(test::boxMesh("pebble", beyond_end, Vec3::Constant(0.004)));
  EXPECT_FALSE(CollisionJudge(sc, robot, 0.0).collides(q));
  EXPECT_TRUE(CollisionJudge(sc, robot, 1e-4).collides(q));
  // And the mesh itself is hit: the same pebble moved onto the cylinder's side.
  scene::Scene side;
  side.meshes.push_back(test::boxMesh("pebble", robot.linkPoses(q)[link7] * Vec3(0.045, 0, 0.03), Vec3::Constant(0.004)));
  EXPECT_EQ(CollisionJudge(side, robot, 0.0).collidingLink(q), std::optional<std::string>("fr3_link7"));
}

// The map is built from dense samples of the box's surfaces. Where the verdict is obvious the
// judge and the map checker must agree:
//  (a) the judge sees a contact -> the map checker, padded by the sampling gap, collides;
//  (b) the judge padded by a voxel diagonal sees none -> the unpadded map checker sees none.
TEST(CollisionJudge, AgreesWithMapCheckerInObviousCases) {
  const robot::RobotModel robot = test::loadUr10e();
  Vec3 c, s;
  scene::Scene sc = boxScene(robot, &c, &s);
  sc.meshes.push_back(test::boxMesh("box2", c + Vec3(0.0, 0.45, -0.2), Vec3(0.2, 0.2, 0.5)));
  const double res = 0.04;
  auto m = map::makeOccupancyMap(test::mapConfig(res), sc.exploration_volume);
  Rng rng(21);
  PointCloud cloud;
  cloud.origin_W = c + Vec3(0, -0.3, 0.4);
  cloud.points_W = test::samplePointsOnMeshes(sc.meshes, 60000, rng);
  m->integrate(cloud);

  planning::CollisionConfig cf;
  cf.unknown_is_obstacle = false;
  cf.padding_m = 0.03;  // >> the largest gap between surface samples (~1 cm)
  const planning::CollisionChecker padded_map(robot, *m, cf);
  cf.padding_m = 0.0;
  const planning::CollisionChecker bare_map(robot, *m, cf);
  const CollisionJudge judge(sc, robot, 0.0);
  const CollisionJudge fat_judge(sc, robot, res * std::sqrt(3.0) + 1e-3);

  EXPECT_TRUE(judge.collides(kThrough));
  EXPECT_TRUE(bare_map.mapCollides(kThrough));
  EXPECT_FALSE(fat_judge.collides(kAway));
  EXPECT_FALSE(padded_map.mapCollides(kAway));

  Rng qr(22);
  int judged = 0, clear = 0;
  for (int i = 0; i < 600; ++i) {
    // Configurations around the box, so that both verdicts occur often.
    VectorX q = kThrough;
    for (int j = 0; j < 6; ++j) q[j] += qr.uniform(-0.6, 0.6);
    if (judge.collides(q)) {
      ++judged;
      EXPECT_TRUE(padded_map.mapCollides(q)) << i;
    }
    if (!fat_judge.collides(q)) {
      ++clear;
      EXPECT_FALSE(bare_map.mapCollides(q)) << i;
    }
  }
  EXPECT_GT(judged, 50);
  EXPECT_GT(clear, 50);
}

}  // namespace
}  // namespace nbv::judge

// MotionPlanner on synthetic maps: a detour around a wall the straight line hits, reproducibility,
// statuses for bad start/goal and an enclosed goal, and the dense-path guarantees.
#include <gtest/gtest.h>

#include "nbv/planning/motion_planner.hpp"
#include "planning_test_util.hpp"

namespace nbv::planning {
namespace {

VectorX q6(double a, double b, double c, double d, double e, double f) {
  VectorX q(6);
  q << a, b, c, d, e, f;
  return q;
}

const VectorX kStart = q6(-1.2, -1.2, 1.3, -1.6, -1.5708, 0.0);
const VectorX kGoal = q6(1.2, -1.2, 1.3, -1.6, -1.5708, 0.0);
const VectorX kMid = q6(0.0, -1.2, 1.3, -1.6, -1.5708, 0.0);  // on the straight line, inside the wall

class PlannerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    robot_ = new robot::RobotModel(test::loadUr10e());
    // A solid 0.36 m block around the flange at the straight line's midpoint.
    const Vec3 p = robot_->flangePose(kMid).translation();
    const Aabb block{p - Vec3::Constant(0.18), p + Vec3::Constant(0.18)};
    const Aabb volume{block.min - Vec3::Constant(0.4), block.max + Vec3::Constant(0.4)};
    wall_map_ = map::makeOccupancyMap(test::mapConfig(0.04), volume).release();
    wall_map_->integrate(test::solidBlockCloud(block, 0.04, p + Vec3(0, 0, 0.5)));
  }
  static void TearDownTestSuite() {
    delete wall_map_;
    delete robot_;
  }
  static PlannerConfig config() {
    PlannerConfig c;
    c.time_limit_s = 20.0;  // generous: these plans take milliseconds, and must not time out under ASan
    c.collision.unknown_is_obstacle = false;
    return c;
  }
  static void expectDensePathValid(const PlanResult& r, const CollisionChecker& checker, const VectorX& start,
                                   const VectorX& goal, double step) {
    ASSERT_EQ(r.status, PlanStatus::Success) << r.message;
    ASSERT_GE(r.waypoints.size(), 2u);
    ASSERT_GE(r.interpolated.size(), r.waypoints.size());
    EXPECT_EQ(r.interpolated.front(), start);
    EXPECT_EQ(r.interpolated.back(), goal);
    EXPECT_EQ(r.waypoints.front(), start);
    EXPECT_EQ(r.waypoints.back(), goal);
    for (std::size_t i = 0; i < r.interpolated.size(); ++i) {
      EXPECT_TRUE(checker.isValid(r.interpolated[i])) << "state " << i;
      if (i) {
        EXPECT_LE((r.interpolated[i] - r.interpolated[i - 1]).cwiseAbs().maxCoeff(), step + 1e-12);
      }
    }
  }
  static robot::RobotModel* robot_;
  static map::OccupancyMap* wall_map_;
};
robot::RobotModel* PlannerTest::robot_ = nullptr;
map::OccupancyMap* PlannerTest::wall_map_ = nullptr;

TEST_F(PlannerTest, DetoursAroundWallTheStraightLineHits) {
  const PlannerConfig cfg = config();
  const CollisionChecker checker(*robot_, *wall_map_, cfg.collision);
  ASSERT_TRUE(checker.isValid(kStart));
  ASSERT_TRUE(checker.isValid(kGoal));
  ASSERT_FALSE(checker.isValid(kMid));
  int blocked = 0;
  for (int k = 0; k <= 100; ++k) blocked += !checker.isValid(kStart + (k / 100.0) * (kGoal - kStart));
  EXPECT_GT(blocked, 3);

  const MotionPlanner planner(*robot_, cfg);
  const PlanResult r = planner.plan(*wall_map_, kStart, kGoal, 1);
  expectDensePathValid(r, checker, kStart, kGoal, cfg.interpolation_step_rad);
  EXPECT_GT(r.planning_time_s, 0.0);
  std::printf("[ plan ] %s, %.3f s\n", r.message.c_str(), r.planning_time_s);
}

TEST_F(PlannerTest, SameSeedSamePathWithinOneProcess) {
  const MotionPlanner planner(*robot_, config());
  const PlanResult a = planner.plan(*wall_map_, kStart, kGoal, 3);
  const PlanResult other = planner.plan(*wall_map_, kStart, kGoal, 4);  // an unrelated plan in between
  const PlanResult b = planner.plan(*wall_map_, kStart, kGoal, 3);
  ASSERT_TRUE(a.ok()) << a.message;
  ASSERT_TRUE(b.ok()) << b.message;
  ASSERT_TRUE(other.ok()) << other.message;
  ASSERT_EQ(a.waypoints.size(), b.waypoints.size());
  for (std::size_t i = 0; i < a.waypoints.size(); ++i) EXPECT_EQ(a.waypoints[i], b.waypoints[i]) << i;
  ASSERT_EQ(a.interpolated.size(), b.interpolated.size());
  for (std::size_t i = 0; i < a.interpolated.size(); ++i) EXPECT_EQ(a.interpolated[i], b.interpolated[i]) << i;
}

TEST_F(PlannerTest, DifferentGoalsAndBackends) {
  const PlannerConfig cfg = config();
  const CollisionChecker checker(*robot_, *wall_map_, cfg.collision);
  const VectorX goal2 = q6(1.0, -1.4, 1.5, -1.6, -1.5708, 0.5);
  ASSERT_TRUE(checker.isValid(goal2));
  const MotionPlanner planner(*robot_, cfg);
  const PlanResult r1 = planner.plan(*wall_map_, kStart, kGoal, 5);
  const PlanResult r2 = planner.plan(*wall_map_, kStart, goal2, 5);
  expectDensePathValid(r1, checker, kStart, kGoal, cfg.interpolation_step_rad);
  expectDensePathValid(r2, checker, kStart, goal2, cfg.interpolation_step_rad);
  EXPECT_NE(r1.interpolated.back(), r2.interpolated.back());

  PlannerConfig fcl_cfg = cfg;
  fcl_cfg.collision.backend = "fcl";
  const PlanResult r3 = MotionPlanner(*robot_, fcl_cfg).plan(*wall_map_, kStart, kGoal, 5);
  // The backends agree, so the fast checker accepts the FCL-planned path, and with the same seed
  // the path is the same.
  expectDensePathValid(r3, checker, kStart, kGoal, cfg.interpolation_step_rad);
  ASSERT_EQ(r3.waypoints.size(), r1.waypoints.size());
  for (std::size_t i = 0; i < r1.waypoints.size(); ++i) EXPECT_EQ(r3.waypoints[i], r1.waypoints[i]);
}

TEST_F(PlannerTest, InvalidStartAndGoal) {
  const MotionPlanner planner(*robot_, config());
  const PlanResult s = planner.plan(*wall_map_, kMid, kGoal, 1);
  EXPECT_EQ(s.status, PlanStatus::InvalidStart);
  EXPECT_TRUE(s.waypoints.empty());
  EXPECT_NE(s.message.find("start"), std::string::npos) << s.message;
  const PlanResult g = planner.plan(*wall_map_, kStart, kMid, 1);
  EXPECT_EQ(g.status, PlanStatus::InvalidGoal);
  EXPECT_TRUE(g.interpolated.empty());
  VectorX beyond = kGoal;
  beyond[0] = robot_->upperLimits()[0] + 0.5;
  EXPECT_EQ(planner.plan(*wall_map_, kStart, beyond, 1).status, PlanStatus::InvalidGoal);
  EXPECT_THROW(planner.plan(*wall_map_, kStart, VectorX::Zero(2), 1), std::invalid_argument);
  EXPECT_STREQ(toString(PlanStatus::InvalidGoal), "invalid_goal");
}

// The goal is valid but the arm's wrist and camera sit in a pocket of occupied voxels that hugs
// them (2 cm of room): no plan can reach it.
TEST_F(PlannerTest, EnclosedGoalIsNotReached) {
  PlannerConfig cfg = config();
  cfg.time_limit_s = 0.5;
  const VectorX goal = q6(0.5, -1.0, 1.2, -1.7, -1.5708, 0.3);
  const Vec3 p = robot_->flangePose(goal).translation();
  const double res = 0.04, radius = 0.3;
  const Aabb region{p - Vec3::Constant(radius), p + Vec3::Constant(radius)};
  auto m = map::makeOccupancyMap(test::mapConfig(res),
                                 Aabb{region.min - Vec3::Constant(0.2), region.max + Vec3::Constant(0.2)});
  const auto tube = test::placedShapes(*robot_, goal, cfg.collision.padding_m + 0.02);
  PointCloud cage;
  cage.origin_W = p + Vec3(0, 0, 0.45);
  const map::VoxelGrid g = map::VoxelGrid::covering(region, res);
  for (std::size_t i = 0; i < g.count(); ++i) {
    const map::VoxelIndex idx = g.fromLinear(i);
    const Vec3 c = g.center(idx);
    if ((c - p).norm() > radius) continue;
    const Vec3 bmin = idx.cast<double>() * res, bmax = bmin + Vec3::Constant(res);
    bool in_tube = false;
    for (const auto& s : tube) in_tube = in_tube || geom::shapeAabbOverlap(s, bmin, bmax);
    if (!in_tube) cage.points_W.push_back(c.cast<float>());
  }
  m->integrate(cage);
  const CollisionChecker checker(*robot_, *m, cfg.collision);
  ASSERT_TRUE(checker.isValid(goal)) << checker.firstCollision(goal)->describe();
  ASSERT_TRUE(checker.isValid(kStart));
  const PlanResult r = MotionPlanner(*robot_, cfg).plan(*m, kStart, goal, 2);
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE(r.status == PlanStatus::Timeout || r.status == PlanStatus::Approximate ||
              r.status == PlanStatus::Failed)
      << toString(r.status);
  EXPECT_TRUE(r.waypoints.empty());
  EXPECT_LT(r.planning_time_s, 5.0);
  std::printf("[ enclosed ] %s: %s\n", toString(r.status), r.message.c_str());
}

}  // namespace
}  // namespace nbv::planning

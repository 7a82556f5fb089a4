// MotionPlanner on synthetic maps: a detour around a wall the straight line hits, reproducibility,
// statuses for bad start/goal and an enclosed goal, and the dense-path guarantees; the direct
// segment, shortcutting to convergence, unknown space as an obstacle, the planner choice.
#include <gtest/gtest.h>

#include "nbv/collision_reference/fcl_reference.hpp"
#include "nbv/core/error.hpp"
#include "nbv/planning/motion_planner.hpp"
#include "planning_test_util.hpp"

namespace nbv::planning {
namespace {

using test::q6;
const VectorX& kStart = test::kWallStart;
const VectorX& kGoal = test::kWallGoal;
const VectorX& kMid = test::kWallMid;  // on the straight line, inside the wall

class PlannerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    robot_ = new robot::RobotModel(test::loadUr10e());
    wall_map_ = test::wallMap(*robot_).release();
  }
  static void TearDownTestSuite() {
    delete wall_map_;
    delete robot_;
  }
  static PlannerConfig config() {
    PlannerConfig c;
    c.time_limit_s = 20.0;  // generous: these plans take milliseconds, and must not time out under ASan
    c.collision.unknown_is_obstacle = false;
    // These tests are about the joint-space planner; the camera line in front of it has its own
    // tests (test_camera_line.cpp, CameraLineFirstThenTheJointPlanner below).
    c.camera_line.enabled = false;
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
  static double jointLength(const std::vector<VectorX>& path) {
    double l = 0;
    for (std::size_t i = 1; i < path.size(); ++i) l += (path[i] - path[i - 1]).norm();
    return l;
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

TEST_F(PlannerTest, CameraLineFirstThenTheJointPlanner) {
  PlannerConfig cfg = config();
  cfg.camera_line.enabled = true;
  const CollisionChecker checker(*robot_, *wall_map_, cfg.collision);
  const MotionPlanner planner(*robot_, cfg);
  // The wall blocks the straight joint segment; whatever blocks the camera line too sends the
  // plan to RRT-Connect, and either way the path is fully checked and reaches the goal's view.
  const PlanResult r = planner.plan(checker, kStart, kGoal, 1);
  ASSERT_TRUE(r.ok()) << r.message;
  for (const VectorX& q : r.interpolated) EXPECT_TRUE(checker.isValid(q));
  const Isometry3 end = robot_->cameraPose(r.interpolated.back()), want = robot_->cameraPose(kGoal);
  EXPECT_LT((end.translation() - want.translation()).norm(), 1e-6);
  EXPECT_EQ(r.camera_line, !r.direct && r.shortcut_rounds == 0 && r.waypoints.size() == 2 && r.message.find("camera line") == 0);
  // Into free space nearby: the camera line is taken, and the camera travels the straight distance.
  VectorX near = kStart;
  near[0] += 0.2;
  near[3] += 0.1;
  ASSERT_TRUE(checker.isValid(near));
  const PlanResult l = planner.plan(checker, kStart, near, 1);
  ASSERT_TRUE(l.ok()) << l.message;
  EXPECT_TRUE(l.camera_line) << l.message;
  double cam = 0;
  for (std::size_t i = 1; i < l.interpolated.size(); ++i)
    cam += (robot_->cameraPose(l.interpolated[i]).translation() - robot_->cameraPose(l.interpolated[i - 1]).translation()).norm();
  const double straight = (robot_->cameraPose(near).translation() - robot_->cameraPose(kStart).translation()).norm();
  EXPECT_LT(cam, 1.02 * straight + 1e-3);
  cfg.camera_line.enabled = false;
  const PlanResult j = MotionPlanner(*robot_, cfg).plan(checker, kStart, near, 1);
  ASSERT_TRUE(j.ok());
  EXPECT_FALSE(j.camera_line);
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

  const CollisionChecker fcl(*robot_, *wall_map_, cfg.collision, collision_reference::fclMapReference());
  const PlanResult r3 = planner.plan(fcl, kStart, kGoal, 5);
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
    for (const auto& s : tube) in_tube = in_tube || robot::geom::shapeAabbOverlap(s, bmin, bmax);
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

// Beside the wall, start and goal see each other: the straight segment is the path.
TEST_F(PlannerTest, DirectSegmentWhenFree) {
  const PlannerConfig cfg = config();
  const VectorX near_goal = q6(-0.8, -1.3, 1.4, -1.6, -1.5708, 0.3);
  const CollisionChecker checker(*robot_, *wall_map_, cfg.collision);
  const PlanResult r = MotionPlanner(*robot_, cfg).plan(*wall_map_, kStart, near_goal, 1);
  expectDensePathValid(r, checker, kStart, near_goal, cfg.interpolation_step_rad);
  EXPECT_TRUE(r.direct);
  EXPECT_EQ(r.waypoints.size(), 2u);
  EXPECT_NE(r.message.find("direct"), std::string::npos) << r.message;

  // Through the wall it is not.
  const PlanResult w = MotionPlanner(*robot_, cfg).plan(*wall_map_, kStart, kGoal, 1);
  ASSERT_TRUE(w.ok()) << w.message;
  EXPECT_FALSE(w.direct);
  EXPECT_GT(w.waypoints.size(), 2u);
}

// Same seed, same RRT-Connect path; shortcutting to convergence ends no longer than one
// simplifyMax, every dense state is valid, and it is reproducible.
TEST_F(PlannerTest, ShortcutToConvergenceNoLongerThanSimplifyMax) {
  PlannerConfig once = config();
  once.shortcut_rounds_max = 0;
  const PlannerConfig converge = config();
  const CollisionChecker checker(*robot_, *wall_map_, converge.collision);
  double sum_once = 0, sum_converge = 0;
  for (std::uint64_t seed : {1, 2, 3, 4, 5, 6}) {
    const PlanResult a = MotionPlanner(*robot_, once).plan(*wall_map_, kStart, kGoal, seed);
    const PlanResult b = MotionPlanner(*robot_, converge).plan(*wall_map_, kStart, kGoal, seed);
    expectDensePathValid(a, checker, kStart, kGoal, once.interpolation_step_rad);
    expectDensePathValid(b, checker, kStart, kGoal, converge.interpolation_step_rad);
    EXPECT_GE(b.shortcut_rounds, 1);
    EXPECT_LE(b.shortcut_rounds, converge.shortcut_rounds_max);
    EXPECT_LE(jointLength(b.waypoints), jointLength(a.waypoints) + 1e-9) << "seed " << seed;
    sum_once += jointLength(a.waypoints);
    sum_converge += jointLength(b.waypoints);
    const PlanResult again = MotionPlanner(*robot_, converge).plan(*wall_map_, kStart, kGoal, seed);
    ASSERT_EQ(again.waypoints.size(), b.waypoints.size());
    for (std::size_t i = 0; i < b.waypoints.size(); ++i) EXPECT_EQ(again.waypoints[i], b.waypoints[i]);
  }
  std::printf("[ shortcut ] joint path length, 6 seeds: simplifyMax %.3f rad, to convergence %.3f rad\n",
              sum_once / 6, sum_converge / 6);
}

// The wall again, but never observed: its voxels are unknown, which is an obstacle by default.
// The plan goes around it; only with unknown_is_obstacle off does the straight segment through it
// come back.
TEST_F(PlannerTest, UnknownSpaceStillBlocks) {
  const Vec3 p = robot_->flangePose(kMid).translation();
  const Aabb block{p - Vec3::Constant(0.18), p + Vec3::Constant(0.18)};
  auto unseen = map::makeOccupancyMap(test::mapConfig(0.04), block);  // nothing integrated
  PlannerConfig cfg = config();
  cfg.collision.unknown_is_obstacle = true;
  const CollisionChecker checker(*robot_, *unseen, cfg.collision);
  ASSERT_TRUE(checker.isValid(kStart));
  ASSERT_TRUE(checker.isValid(kGoal));
  ASSERT_FALSE(checker.isValid(kMid));
  for (std::uint64_t seed : {1, 2, 3}) {
    const PlanResult r = MotionPlanner(*robot_, cfg).plan(*unseen, kStart, kGoal, seed);
    expectDensePathValid(r, checker, kStart, kGoal, cfg.interpolation_step_rad);
    EXPECT_FALSE(r.direct);
    for (const VectorX& q : r.interpolated) EXPECT_FALSE(checker.mapCollides(q));
  }
  cfg.collision.unknown_is_obstacle = false;
  const PlanResult through = MotionPlanner(*robot_, cfg).plan(*unseen, kStart, kGoal, 1);
  ASSERT_TRUE(through.ok()) << through.message;
  EXPECT_TRUE(through.direct);
}

// The safety net: a shortcutting time limit that has always passed stops after one round, and the
// path is still complete and checked.
TEST_F(PlannerTest, ShortcutTimeLimitCutsOffSafely) {
  PlannerConfig cfg = config();
  cfg.shortcut_time_limit_s = 1e-9;
  cfg.shortcut_tolerance = 0;
  const CollisionChecker checker(*robot_, *wall_map_, cfg.collision);
  const PlanResult r = MotionPlanner(*robot_, cfg).plan(*wall_map_, kStart, kGoal, 2);
  expectDensePathValid(r, checker, kStart, kGoal, cfg.interpolation_step_rad);
  EXPECT_EQ(r.shortcut_rounds, 1);
  EXPECT_NE(r.message.find("cut off"), std::string::npos) << r.message;
}

// The asymptotically optimal planners run (BIT* with the own informed sampler, see
// motion_planner.cpp: OMPL's crashed here) and stop near their time limit. BIT* finds the detour
// in milliseconds; RRT* may not within the limit under a sanitizer, but any path it returns is
// checked like every other.
TEST_F(PlannerTest, AsymptoticallyOptimalPlanners) {
  for (const char* name : {"rrt_star", "bit_star"}) {
    PlannerConfig cfg = config();
    cfg.planner = name;
    cfg.time_limit_s = 1.0;
    const CollisionChecker checker(*robot_, *wall_map_, cfg.collision);
    const PlanResult r = MotionPlanner(*robot_, cfg).plan(checker, kStart, kGoal, 3);
    if (std::string(name) == "bit_star" || r.ok()) {
      expectDensePathValid(r, checker, kStart, kGoal, cfg.interpolation_step_rad);
      EXPECT_NE(r.message.find(name), std::string::npos) << r.message;
    } else {
      EXPECT_TRUE(r.status == PlanStatus::Timeout || r.status == PlanStatus::Approximate) << toString(r.status);
    }
    EXPECT_LT(r.planning_time_s, 5.0) << name;
    std::printf("[ %s ] %s: %s, %.3f s, joint length %.3f\n", name, toString(r.status), r.message.c_str(),
                r.planning_time_s, jointLength(r.waypoints));
  }
}

TEST(PlannerConfigYaml, PlannerChoiceAndShortcutKeys) {
  const auto r = YamlReader::fromString(
      "planning:\n  planner: bit_star\n  try_direct: false\n  shortcut_rounds_max: 0\n  shortcut_tolerance: 0.01\n"
      "  shortcut_time_limit_s: 0.5\n",
      "cfg.yaml");
  const PlannerConfig c = loadPlannerConfig(r.child("planning"));
  EXPECT_EQ(c.planner, "bit_star");
  EXPECT_FALSE(c.try_direct);
  EXPECT_EQ(c.shortcut_rounds_max, 0);
  EXPECT_DOUBLE_EQ(c.shortcut_tolerance, 0.01);
  EXPECT_DOUBLE_EQ(c.shortcut_time_limit_s, 0.5);
  const PlannerConfig defaults =
      loadPlannerConfig(YamlReader::fromString("planning: {}\n", "cfg.yaml").child("planning"));
  EXPECT_EQ(defaults.planner, "rrt_connect");
  EXPECT_TRUE(defaults.try_direct);

  auto expectError = [](const std::string& yaml, const std::vector<std::string>& needles) {
    try {
      loadPlannerConfig(YamlReader::fromString(yaml, "cfg.yaml").child("planning"));
      ADD_FAILURE() << "no error for " << yaml;
    } catch (const InputError& e) {
      for (const auto& n : needles) EXPECT_NE(std::string(e.what()).find(n), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("cfg.yaml"), std::string::npos) << e.what();
    }
  };
  expectError("planning:\n  planner: rrt_sharp\n", {"planner", "rrt_sharp"});
  expectError("planning:\n  shortcut_rounds_max: -1\n", {"shortcut_rounds_max"});
  expectError("planning:\n  shortcut_tolerance: 1.5\n", {"shortcut_tolerance"});
  expectError("planning:\n  shortcut_time_limit_s: -1\n", {"shortcut_time_limit_s"});

  // configs/default.yaml states the struct defaults (tests/unit/io compares the run config's JSON,
  // which lists only the keys io serialises; this covers every planning key).
  const PlannerConfig from_file =
      loadPlannerConfig(YamlReader::fromFile(std::string(NBV_SOURCE_DIR) + "/configs/default.yaml").child("planning"));
  const PlannerConfig d;
  EXPECT_EQ(from_file.time_limit_s, d.time_limit_s);
  EXPECT_EQ(from_file.range_rad, d.range_rad);
  EXPECT_EQ(from_file.validity_resolution, d.validity_resolution);
  EXPECT_EQ(from_file.interpolation_step_rad, d.interpolation_step_rad);
  EXPECT_EQ(from_file.simplify, d.simplify);
  EXPECT_EQ(from_file.planner, d.planner);
  EXPECT_EQ(from_file.try_direct, d.try_direct);
  EXPECT_EQ(from_file.shortcut_rounds_max, d.shortcut_rounds_max);
  EXPECT_EQ(from_file.shortcut_tolerance, d.shortcut_tolerance);
  EXPECT_EQ(from_file.shortcut_time_limit_s, d.shortcut_time_limit_s);
  EXPECT_EQ(from_file.camera_line.enabled, d.camera_line.enabled);
  EXPECT_EQ(from_file.camera_line.step_m, d.camera_line.step_m);
  EXPECT_EQ(from_file.camera_line.step_rad, d.camera_line.step_rad);
  EXPECT_EQ(from_file.camera_line.max_joint_step_rad, d.camera_line.max_joint_step_rad);
  EXPECT_EQ(from_file.camera_line.around_base, d.camera_line.around_base);
  EXPECT_EQ(from_file.collision.padding_m, d.collision.padding_m);
  EXPECT_EQ(from_file.collision.unknown_is_obstacle, d.collision.unknown_is_obstacle);
  EXPECT_EQ(from_file.collision.backend, d.collision.backend);
  EXPECT_EQ(from_file.collision.self_padding_m, d.collision.self_padding_m);
  EXPECT_EQ(from_file.collision.mounting_plane, d.collision.mounting_plane);

  PlannerConfig bad;
  bad.planner = "prm";
  const robot::RobotModel robot = test::loadUr10e();
  EXPECT_THROW(MotionPlanner(robot, bad), InputError);
}

}  // namespace
}  // namespace nbv::planning

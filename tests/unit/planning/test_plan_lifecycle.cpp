// The parts of a plan, each alone (OMPL's lifecycle, issue 23): the set-up over one collision
// snapshot (PlanningSession), solve (direct segment or planner), and the post-processing
// (shortcutPath, densifyPath, firstInvalidState); then that one session answers several problems
// exactly as a fresh planner per problem does.
#include <gtest/gtest.h>

#include "nbv/planning/motion_planner.hpp"
#include "planning_test_util.hpp"

namespace nbv::planning {
namespace {

using test::q6;
const VectorX& kStart = test::kWallStart;
const VectorX& kGoal = test::kWallGoal;
const VectorX& kMid = test::kWallMid;

class LifecycleTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    robot_ = new robot::RobotModel(test::loadUr10e());
    wall_map_ = test::wallMap(*robot_).release();
    const Aabb far_volume{Vec3(3, 3, 3), Vec3(3.4, 3.4, 3.4)};
    empty_map_ = map::makeOccupancyMap(test::mapConfig(0.04), far_volume).release();
  }
  static void TearDownTestSuite() {
    delete empty_map_;
    delete wall_map_;
    delete robot_;
  }
  static PlannerConfig config() {
    PlannerConfig c;
    c.time_limit_s = 20.0;
    c.collision.unknown_is_obstacle = false;
    c.camera_line.enabled = false;
    return c;
  }
  static robot::RobotModel* robot_;
  static map::OccupancyMap* wall_map_;
  static map::OccupancyMap* empty_map_;
};
robot::RobotModel* LifecycleTest::robot_ = nullptr;
map::OccupancyMap* LifecycleTest::wall_map_ = nullptr;
map::OccupancyMap* LifecycleTest::empty_map_ = nullptr;

TEST_F(LifecycleTest, SetUpGivesTheDenseMotionCheckOverTheSnapshot) {
  const MotionPlanner planner(*robot_, config());
  const CollisionChecker checker(*robot_, *wall_map_, planner.config().collision);
  const PlanningSession session(planner, checker);
  double extent2 = 0;
  for (int i = 0; i < robot_->dof(); ++i) extent2 += std::pow(robot_->upperLimits()[i] - robot_->lowerLimits()[i], 2);
  EXPECT_DOUBLE_EQ(session.maxL2Step(), planner.config().validity_resolution * std::sqrt(extent2));
  ASSERT_TRUE(checker.isValid(kStart));
  ASSERT_FALSE(checker.isValid(kMid));
  EXPECT_FALSE(session.segmentValid(kStart, kGoal));  // through the wall
  EXPECT_TRUE(session.segmentValid(kStart, kStart + 0.01 * (kGoal - kStart)));
}

TEST_F(LifecycleTest, SolveTakesTheFreeSegmentElseThePlanner) {
  const MotionPlanner planner(*robot_, config());
  const CollisionChecker free_checker(*robot_, *empty_map_, planner.config().collision);
  PlanningSession free_session(planner, free_checker);
  const SolveResult direct = free_session.solve(kStart, kGoal, 7);
  ASSERT_EQ(direct.status, PlanStatus::Success) << direct.message;
  EXPECT_TRUE(direct.direct);
  EXPECT_EQ(direct.waypoints, (std::vector<VectorX>{kStart, kGoal}));

  const CollisionChecker wall_checker(*robot_, *wall_map_, planner.config().collision);
  PlanningSession wall_session(planner, wall_checker);
  const SolveResult around = wall_session.solve(kStart, kGoal, 7);
  ASSERT_EQ(around.status, PlanStatus::Success) << around.message;
  EXPECT_FALSE(around.direct);
  ASSERT_GE(around.waypoints.size(), 3u);
  for (std::size_t i = 1; i < around.waypoints.size(); ++i)
    EXPECT_TRUE(wall_session.segmentValid(around.waypoints[i - 1], around.waypoints[i])) << "segment " << i;
}

TEST_F(LifecycleTest, ShortcutPathShortensAndKeepsEverySegmentValid) {
  // A detour through a far corner of an empty space: the shortcut straightens it.
  const VectorX corner = q6(0.0, -2.5, 2.5, -0.5, -1.5708, 2.0);
  std::vector<VectorX> detour;
  for (int k = 0; k <= 10; ++k) detour.push_back(kStart + (k / 10.0) * (corner - kStart));
  for (int k = 1; k <= 10; ++k) detour.push_back(corner + (k / 10.0) * (kGoal - corner));
  const auto length = [](const std::vector<VectorX>& p) {
    double l = 0;
    for (std::size_t i = 1; i < p.size(); ++i) l += (p[i] - p[i - 1]).norm();
    return l;
  };
  int checks = 0;
  const SegmentCheck all_valid = [&](const VectorX&, const VectorX&) { return ++checks, true; };
  const ShortcutResult r = shortcutPath(detour, all_valid, config(), 3);
  EXPECT_GT(checks, 0);
  EXPECT_GE(r.rounds, 1);
  EXPECT_FALSE(r.cut_off);
  EXPECT_EQ(r.waypoints.front(), kStart);
  EXPECT_EQ(r.waypoints.back(), kGoal);
  EXPECT_LT(length(r.waypoints), 0.9 * length(detour));
  // A check that refuses every new segment leaves the path as it was.
  const ShortcutResult none = shortcutPath(detour, [](const VectorX&, const VectorX&) { return false; }, config(), 3);
  EXPECT_EQ(none.waypoints, detour);
  // Same seed, same path.
  EXPECT_EQ(shortcutPath(detour, all_valid, config(), 3).waypoints, r.waypoints);
}

TEST_F(LifecycleTest, DensifyPathBoundsEveryStepAndKeepsTheWaypoints) {
  const std::vector<VectorX> w = {kStart, kMid, kGoal};
  const double step = 0.02, max_l2 = 0.03;
  const std::vector<VectorX> d = densifyPath(w, step, max_l2);
  ASSERT_GE(d.size(), 3u);
  EXPECT_EQ(d.front(), kStart);
  EXPECT_EQ(d.back(), kGoal);
  EXPECT_NE(std::find(d.begin(), d.end(), kMid), d.end());
  for (std::size_t i = 1; i < d.size(); ++i) {
    EXPECT_LE((d[i] - d[i - 1]).cwiseAbs().maxCoeff(), step + 1e-12) << i;
    EXPECT_LE((d[i] - d[i - 1]).norm(), max_l2 + 1e-12) << i;
  }
  // Fewest equal steps: 1.2 rad on joint 0 per segment at 0.02 rad is 60 steps each.
  EXPECT_EQ(d.size(), 1u + 60u + 60u);
  EXPECT_TRUE(densifyPath({}, step, max_l2).empty());
}

TEST_F(LifecycleTest, FinalCheckNamesTheFirstInvalidState) {
  const CollisionChecker checker(*robot_, *wall_map_, config().collision);
  EXPECT_FALSE(firstInvalidState(checker, {kStart, kGoal}).has_value());
  const std::optional<std::string> bad = firstInvalidState(checker, {kStart, kMid, kGoal});
  ASSERT_TRUE(bad.has_value());
  EXPECT_NE(bad->find("interpolated state 1/3"), std::string::npos) << *bad;
}

TEST_F(LifecycleTest, OneSessionPlansAsAFreshPlannerPerProblem) {
  const MotionPlanner planner(*robot_, config());
  const CollisionChecker checker(*robot_, *wall_map_, planner.config().collision);
  PlanningSession session(planner, checker);
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const PlanResult shared = session.plan(kStart, kGoal, seed);
    const PlanResult fresh = planner.plan(checker, kStart, kGoal, seed);
    ASSERT_EQ(shared.status, PlanStatus::Success) << shared.message;
    EXPECT_EQ(shared.waypoints, fresh.waypoints) << "seed " << seed;
    EXPECT_EQ(shared.interpolated, fresh.interpolated) << "seed " << seed;
    EXPECT_EQ(shared.shortcut_rounds, fresh.shortcut_rounds);
  }
}

TEST(PlannerRegistry, NamesTheAllowedValuesAndTheError) {
  EXPECT_EQ(planners().names(), (std::vector<std::string>{"rrt_connect", "rrt_star", "bit_star"}));
  EXPECT_FALSE(planners().get("rrt_connect").optimizing);
  EXPECT_TRUE(planners().get("bit_star").optimizing);
  PlannerConfig c;
  c.planner = "prm";
  try {
    c.validate("planning");
    ADD_FAILURE() << "prm accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("one of rrt_connect, rrt_star, bit_star"), std::string::npos) << e.what();
  }
  EXPECT_EQ(collisionBackends().names(), (std::vector<std::string>{"fast"}));
  EXPECT_STREQ(toString(PlanStatus::NotTried), "not_tried");
}

}  // namespace
}  // namespace nbv::planning

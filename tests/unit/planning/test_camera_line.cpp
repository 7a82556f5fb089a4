#include <gtest/gtest.h>

#include "nbv/planning/camera_line.hpp"
#include "planning_test_util.hpp"

using namespace nbv;

namespace {

struct LineWorld {
  robot::RobotModel robot = test::loadUr10e();
  // A volume far from the arm: nothing in it matters, everything near the arm is free.
  std::unique_ptr<map::OccupancyMap> empty =
      map::makeOccupancyMap(test::mapConfig(0.04), Aabb{Vec3(3, 3, 0), Vec3(3.5, 3.5, 0.5)});
  planning::CollisionChecker checker{robot, *empty, planning::CollisionConfig{}};
  VectorX q0 = (VectorX(6) << 0.0, -2.0, 1.05, -1.6, -1.5708, 0.0).finished();
};

/// A valid configuration with the camera far from the base axis (away from the shoulder
/// singularity, where IK branches meet).
VectorX outstretched(const LineWorld& w, Rng& rng) {
  for (int i = 0; i < 10000; ++i) {
    const VectorX q = w.robot.randomConfiguration(rng);
    const Vec3 c = w.robot.cameraPose(q).translation();
    if (c.head<2>().norm() > 0.9 && c.z() > 0.4 && c.z() < 1.0 && std::abs(std::sin(q[4])) > 0.5 && w.checker.isValid(q))
      return q;
  }
  return {};
}

double cameraPathLength(const robot::RobotModel& r, const std::vector<VectorX>& path) {
  double len = 0;
  for (std::size_t i = 1; i < path.size(); ++i)
    len += (r.cameraPose(path[i]).translation() - r.cameraPose(path[i - 1]).translation()).norm();
  return len;
}

}  // namespace

TEST(CameraLine, FollowsTheStraightLineBetweenNearbyViews) {
  LineWorld w;
  Rng rng(3);
  int followed = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const VectorX start = outstretched(w, rng);
    ASSERT_EQ(start.size(), 6);
    VectorX goal = start;
    for (int j = 0; j < 6; ++j) goal[j] += rng.uniform(-0.3, 0.3);
    if (!w.checker.isValid(goal)) continue;
    const auto path = planning::cameraLinePath(w.robot, w.checker, start, goal, 0.02, planning::CameraLineConfig{});
    if (!path) continue;
    ++followed;
    ASSERT_GE(path->size(), 2u);
    EXPECT_EQ(path->front(), start);
    // The view is reached: the camera ends at the goal's pose.
    const Isometry3 end = w.robot.cameraPose(path->back()), want = w.robot.cameraPose(goal);
    EXPECT_LT((end.translation() - want.translation()).norm(), 1e-6);
    EXPECT_LT(Quat(end.rotation()).angularDistance(Quat(want.rotation())), 1e-6);
    const Vec3 a = w.robot.cameraPose(start).translation(), b = want.translation();
    const double straight = (b - a).norm();
    // The camera stays on the segment (within the joint interpolation's chord error)...
    for (const VectorX& q : *path) {
      ASSERT_TRUE(w.checker.isValid(q));
      const Vec3 p = w.robot.cameraPose(q).translation();
      const double t = std::clamp((p - a).dot(b - a) / std::max(1e-12, (b - a).squaredNorm()), 0.0, 1.0);
      EXPECT_LT((p - (a + t * (b - a))).norm(), 0.005);
    }
    // ...so it travels the distance between the two poses, no more.
    EXPECT_LT(cameraPathLength(w.robot, *path), straight * 1.02 + 1e-3);
    for (std::size_t i = 1; i < path->size(); ++i)
      EXPECT_LE(((*path)[i] - (*path)[i - 1]).cwiseAbs().maxCoeff(), 0.02 + 1e-9);
  }
  EXPECT_GE(followed, 15);
}

TEST(CameraLine, StaysInItsBranchAndRefusesAnObstacleOnTheLine) {
  LineWorld w;
  Rng rng(1);
  // Same camera pose, other IK branch: the line does not flip the arm to get there; it is already
  // at the view.
  const VectorX q = outstretched(w, rng);
  ASSERT_EQ(q.size(), 6);
  const auto all = w.robot.inverseKinematicsAll(w.robot.cameraPose(q), q, rng);
  ASSERT_GE(all.size(), 2u);
  const VectorX& other = all.back();
  ASSERT_GT((other - q).cwiseAbs().maxCoeff(), 0.5);
  const auto stay = planning::cameraLinePath(w.robot, w.checker, q, other, 0.02, planning::CameraLineConfig{});
  ASSERT_TRUE(stay);
  EXPECT_LT((stay->back() - q).cwiseAbs().maxCoeff(), 1e-6);

  // A start with the camera far out from the base axis, and a goal 1.5 rad round the base: the
  // camera's arc and its chord are ~0.2 m apart in the middle. A block of occupied voxels on the
  // chord's middle blocks the line but neither end state.
  int blocked_lines = 0, around_base = 0;
  for (int trial = 0; trial < 50 && blocked_lines < 3; ++trial) {
    const VectorX start = outstretched(w, rng);
    ASSERT_EQ(start.size(), 6);
    VectorX goal = start;
    goal[0] += start[0] > 0 ? -1.5 : 1.5;
    if (!w.checker.isValid(goal)) continue;
    if (!planning::cameraLinePath(w.robot, w.checker, start, goal, 0.02, planning::CameraLineConfig{})) continue;
    const Vec3 a = w.robot.cameraPose(start).translation(), b = w.robot.cameraPose(goal).translation();
    const Vec3 mid = 0.5 * (a + b);
    const Aabb block{mid - Vec3::Constant(0.06), mid + Vec3::Constant(0.06)};
    auto m = map::makeOccupancyMap(test::mapConfig(0.04),
                                   Aabb{block.min - Vec3::Constant(0.3), block.max + Vec3::Constant(0.3)});
    m->integrate(test::solidBlockCloud(block, 0.04, mid + Vec3(0, 0, 0.6)));
    planning::CollisionConfig cc;
    cc.unknown_is_obstacle = false;
    const planning::CollisionChecker blocked(w.robot, *m, cc);
    if (!blocked.isValid(start) || !blocked.isValid(goal)) continue;
    planning::CameraLineConfig straight_only;
    straight_only.around_base = false;
    EXPECT_FALSE(planning::cameraLinePath(w.robot, blocked, start, goal, 0.02, straight_only));
    // The curve around the base swings the camera outside the chord, past the block.
    if (const auto around = planning::cameraLinePath(w.robot, blocked, start, goal, 0.02, planning::CameraLineConfig{})) {
      for (const VectorX& q_line : *around) ASSERT_TRUE(blocked.isValid(q_line));
      ++around_base;
    }
    ++blocked_lines;
  }
  EXPECT_GE(blocked_lines, 3);
  EXPECT_GE(around_base, 1);
}

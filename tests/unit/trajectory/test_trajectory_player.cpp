// The simulator's trajectory timing (joint_trajectory_controller semantics), without ROS.
#include <gtest/gtest.h>

#include <cmath>

#include "nbv/trajectory/trajectory_player.hpp"

namespace nbv::trajectory {
namespace {

VectorX v1(double a) { return VectorX::Constant(1, a); }

TrajectoryKnot knot(double t, double q) { return {t, v1(q), VectorX()}; }
TrajectoryKnot knotV(double t, double q, double qd) { return {t, v1(q), v1(qd)}; }

TEST(TrajectoryPlayer, LinearWithoutVelocitiesReachesEachPointAtItsTime) {
  TrajectoryPlayer p;
  ASSERT_EQ(p.start(0.0, v1(0), v1(0), {knot(1.0, 1.0), knot(2.0, 3.0)}), "");
  EXPECT_NEAR(p.sample(0.5).q[0], 0.5, 1e-12);
  EXPECT_NEAR(p.sample(1.0).q[0], 1.0, 1e-12);
  EXPECT_NEAR(p.sample(1.5).q[0], 2.0, 1e-12);
  EXPECT_NEAR(p.sample(1.5).qd[0], 2.0, 1e-12);
  EXPECT_FALSE(p.sample(1.99).done);
  const TrajectorySample end = p.sample(5.0);
  EXPECT_TRUE(end.done);
  EXPECT_EQ(end.q[0], 3.0);
  EXPECT_EQ(end.qd[0], 0.0);
  EXPECT_DOUBLE_EQ(p.endTime(), 2.0);
}

TEST(TrajectoryPlayer, CubicWhenEveryPointHasVelocities) {
  TrajectoryPlayer p;
  ASSERT_EQ(p.start(0.0, v1(0), v1(0), {knotV(2.0, 1.0, 0.0)}), "");
  // Rest to rest: s(u) = 3u^2 - 2u^3.
  EXPECT_NEAR(p.sample(1.0).q[0], 0.5, 1e-12);
  EXPECT_NEAR(p.sample(0.5).q[0], 3 * 0.0625 - 2 * 0.015625, 1e-12);
  EXPECT_NEAR(p.sample(1.0).qd[0], 0.75, 1e-12);  // 1.5 / duration
  EXPECT_NEAR(p.sample(1e-9).qd[0], 0.0, 1e-6);
  // Through a point with a velocity, the position and the velocity are met there.
  ASSERT_EQ(p.start(0.0, v1(0), v1(0), {knotV(1.0, 1.0, 2.0), knotV(2.0, 2.0, 0.0)}), "");
  EXPECT_NEAR(p.sample(1.0).q[0], 1.0, 1e-12);
  EXPECT_NEAR(p.sample(1.0).qd[0], 2.0, 1e-12);
}

TEST(TrajectoryPlayer, OneMissingVelocityMakesItLinear) {
  TrajectoryPlayer p;
  ASSERT_EQ(p.start(0.0, v1(0), v1(0), {knotV(1.0, 1.0, 0.0), knot(2.0, 2.0)}), "");
  EXPECT_NEAR(p.sample(0.5).q[0], 0.5, 1e-12);
}

TEST(TrajectoryPlayer, PointsAlreadyPastAreSkipped) {
  TrajectoryPlayer p;
  ASSERT_EQ(p.start(1.5, v1(10), v1(0), {knot(1.0, 1.0), knot(2.5, 3.0)}), "");
  // From where the arm is at 1.5 straight to the next point.
  EXPECT_NEAR(p.sample(2.0).q[0], 6.5, 1e-12);
  EXPECT_NE(p.start(3.0, v1(0), v1(0), {knot(1.0, 1.0), knot(2.0, 2.0)}), "");
}

TEST(TrajectoryPlayer, RefusesBadTrajectoriesAndKeepsTheCurrentOne) {
  TrajectoryPlayer p;
  ASSERT_EQ(p.start(0.0, v1(0), v1(0), {knot(1.0, 1.0)}), "");
  EXPECT_NE(p.start(0.0, v1(0), v1(0), {}), "");
  EXPECT_NE(p.start(0.0, v1(0), v1(0), {knot(1.0, 1.0), knot(1.0, 2.0)}), "");  // time does not increase
  EXPECT_NE(p.start(0.0, v1(0), v1(0), {{1.0, VectorX::Zero(2), VectorX()}}), "");  // wrong size
  EXPECT_NE(p.start(0.0, v1(0), v1(0), {knot(1.0, std::nan(""))}), "");
  EXPECT_NE(p.start(0.0, v1(0), v1(0), {{1.0, v1(1), VectorX::Zero(3)}}), "");  // velocities' size
  EXPECT_TRUE(p.active());
  EXPECT_NEAR(p.sample(0.5).q[0], 0.5, 1e-12);
  p.clear();
  EXPECT_FALSE(p.active());
}

TEST(TrajectoryPlayer, QuinticWhenEveryPointHasVelocitiesAndAccelerations) {
  // A timed path as nbv_explorer sends it: the player follows the controller's quintic, which is
  // the timed motion itself (its acceleration is continuous and within the limit).
  const trajectory::JointLimits limits{v1(1.0), v1(2.0)};
  const trajectory::Trajectory timed = trajectory::parameterise({v1(0), v1(1.5)}, limits);
  std::vector<TrajectoryKnot> knots;
  for (std::size_t i = 1; i < timed.points.size(); ++i)
    knots.push_back({timed.points[i].t, timed.points[i].q, timed.points[i].qd, timed.points[i].qdd});
  TrajectoryPlayer p;
  ASSERT_EQ(p.start(0.0, v1(0), v1(0), knots), "");
  double peak = 0;
  for (double t = 0; t < timed.duration(); t += 0.01) {
    const TrajectorySample s = p.sample(t);
    const trajectory::TrajectoryPoint e = trajectory::sampleQuintic(timed, t);
    EXPECT_NEAR(s.q[0], e.q[0], 1e-9) << t;
    EXPECT_NEAR(s.qd[0], e.qd[0], 1e-9) << t;
    peak = std::max(peak, std::abs(s.qdd[0]));
  }
  EXPECT_LE(peak, 2.0 + 1e-9);
  EXPECT_GT(peak, 1.9);
  EXPECT_TRUE(p.sample(timed.duration() + 0.1).done);
}

}  // namespace
}  // namespace nbv::trajectory

// followMeasured: the ROS arm interfaces' wait for a controller, on a scripted arm and clock.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "nbv/trajectory/path_following.hpp"

namespace nbv::trajectory {
namespace {

VectorX v1(double a) { return VectorX::Constant(1, a); }

std::vector<VectorX> path1(std::initializer_list<double> qs) {
  std::vector<VectorX> p;
  for (double q : qs) p.push_back(v1(q));
  return p;
}

/// A one-joint arm whose measured joint is q(t) on a clock that each poll advances by dt.
struct ScriptedArm {
  std::function<double(double)> q_of_t;
  double t = 0, dt = 0.01;
  std::string fault_at_or_after;  // returned once t >= fault_t
  double fault_t = 1e9;
  double silent_from = 1e9;  // no joint state arrives after this time
  MeasuredArm measured() {
    MeasuredArm m;
    m.fault = [this] { return t >= fault_t ? fault_at_or_after : std::string(); };
    m.last_joints_s = [this] { return std::min(t, silent_from); };
    m.joints = [this] { return v1(q_of_t(t)); };
    m.now_s = [this] { return t; };
    m.wait = [this] { t += dt; };
    return m;
  }
};

TEST(PathFollowing, AnArmThatMovesAlongThePathPassesEveryWaypointOnceInOrder) {
  ScriptedArm arm{[](double t) { return std::min(3.0, t); }};
  std::vector<std::size_t> seen;
  bool arrived_hook = false;
  MeasuredArm m = arm.measured();
  m.arrived = [&] {
    arrived_hook = true;
    EXPECT_EQ(seen.back(), 2u);  // before the goal is reported
  };
  const Following f =
      followMeasured(path1({0, 1, 2, 3}), {0.01, 0.5, 1.0}, m, [&](std::size_t i) { seen.push_back(i); });
  EXPECT_TRUE(f.arrived);
  EXPECT_TRUE(arrived_hook);
  EXPECT_EQ(f.reached, 3u);
  EXPECT_EQ(seen, (std::vector<std::size_t>{0, 1, 2, 3}));
  EXPECT_NEAR(arm.t, 2.99, 0.02);  // arrived within the goal tolerance, not before
}

TEST(PathFollowing, AJumpToTheGoalStillReportsTheWaypointsBetween) {
  ScriptedArm arm{[](double) { return 3.0; }};
  std::vector<std::size_t> seen;
  const Following f =
      followMeasured(path1({0, 1, 2, 3}), {0.01, 0.5, 1.0}, arm.measured(), [&](std::size_t i) { seen.push_back(i); });
  EXPECT_TRUE(f.arrived);
  EXPECT_EQ(seen, (std::vector<std::size_t>{0, 1, 2, 3}));
}

TEST(PathFollowing, ASlowArmIsWaitedForAsLongAsItProgresses) {
  // 0.2 rad/s: 15 s to the goal, three times the stall timeout, yet never 5 s without progress.
  ScriptedArm arm{[](double t) { return std::min(3.0, 0.2 * t); }, 0, 0.05};
  const Following f = followMeasured(path1({0, 1, 2, 3}), {0.01, 5.0, 1.0}, arm.measured(), {});
  EXPECT_TRUE(f.arrived) << f.stopped;
  EXPECT_GT(arm.t, 14.0);
}

TEST(PathFollowing, AStoppedArmIsAStallNamedWithWhereItStopped) {
  ScriptedArm arm{[](double t) { return std::min(1.2, t); }, 0, 0.05};
  std::vector<std::size_t> seen;
  const Following f =
      followMeasured(path1({0, 1, 2, 3}), {0.01, 2.0, 10.0}, arm.measured(), [&](std::size_t i) { seen.push_back(i); });
  EXPECT_FALSE(f.arrived);
  EXPECT_EQ(f.reached, 1u);
  EXPECT_EQ(seen, (std::vector<std::size_t>{0, 1}));
  EXPECT_NE(f.stopped.find("stall_timeout_s 2.00 s"), std::string::npos) << f.stopped;
  EXPECT_NE(f.stopped.find("waypoint 1 of 3"), std::string::npos) << f.stopped;
  EXPECT_NE(f.stopped.find("1.8000 rad"), std::string::npos) << f.stopped;
  // It stopped moving at t = 1.2: the stall is declared just after 2 s without progress.
  EXPECT_GT(arm.t, 3.2);
  EXPECT_LT(arm.t, 3.4);
}

TEST(PathFollowing, TimeSpentAtAWaypointIsNotAStall) {
  ScriptedArm arm{[](double t) { return std::min(3.0, t); }};
  // Sensing at each waypoint takes longer than the stall timeout; the arm is paused meanwhile.
  double paused = 0;
  arm.q_of_t = [&](double t) { return std::min(3.0, t - paused); };
  const Following f = followMeasured(path1({0, 1, 2, 3}), {0.01, 0.5, 1.0}, arm.measured(), [&](std::size_t) {
    arm.t += 1.0;
    paused += 1.0;
  });
  EXPECT_TRUE(f.arrived) << f.stopped;
}

TEST(PathFollowing, AFaultStopsTheArmWithItsReason) {
  ScriptedArm arm{[](double t) { return std::min(3.0, t); }};
  arm.fault_at_or_after = "motion aborted (goal preempted)";
  arm.fault_t = 1.5;
  const Following f = followMeasured(path1({0, 1, 2, 3}), {0.01, 5.0, 1.0}, arm.measured(), {});
  EXPECT_FALSE(f.arrived);
  EXPECT_EQ(f.stopped, "motion aborted (goal preempted)");
  EXPECT_EQ(f.reached, 1u);
}

TEST(PathFollowing, ASilentJointStatesTopicStopsTheArm) {
  // The arm moves on, but no joint state arrives after t = 1.2: after 0.5 s of silence it stops.
  ScriptedArm arm{[](double t) { return std::min(3.0, t); }};
  arm.silent_from = 1.2;
  const Following f = followMeasured(path1({0, 1, 2, 3}), {0.01, 5.0, 0.5}, arm.measured(), {});
  EXPECT_FALSE(f.arrived);
  EXPECT_EQ(f.stopped, "no joint_states for 0.500000 s while moving");
  EXPECT_NEAR(arm.t, 1.71, 0.015);
}

}  // namespace
}  // namespace nbv::trajectory

// rcl_action's rules as GoalTable keeps them (rcl_action/goal_state_machine.c; action_server.c's
// cancel request), and rcl_action's names; no DDS. Fast; label ros2.
#include <gtest/gtest.h>

#include "nbv/ros2/action.hpp"

namespace {

using nbv::ros2::CancelCode;
using nbv::ros2::GoalId;
using nbv::ros2::GoalStatus;
using nbv::ros2::GoalTable;

TEST(Ros2ActionNames, AreRclActionsUnderUnderscoreAction) {
  const nbv::ros2::ActionNames n = nbv::ros2::actionNames("/arm_controller/follow_joint_trajectory");
  EXPECT_EQ(n.send_goal, "/arm_controller/follow_joint_trajectory/_action/send_goal");
  EXPECT_EQ(n.get_result, "/arm_controller/follow_joint_trajectory/_action/get_result");
  EXPECT_EQ(n.cancel_goal, "/arm_controller/follow_joint_trajectory/_action/cancel_goal");
  EXPECT_EQ(n.feedback, "/arm_controller/follow_joint_trajectory/_action/feedback");
  EXPECT_EQ(n.status, "/arm_controller/follow_joint_trajectory/_action/status");
  EXPECT_EQ(nbv::ros2::ddsServiceTopics(n.send_goal).request, "rq/arm_controller/follow_joint_trajectory/_action/send_goalRequest");
  EXPECT_THROW(nbv::ros2::actionNames("relative"), std::invalid_argument);
}

TEST(Ros2GoalId, IsARandomVersion4Uuid) {
  const GoalId a = nbv::ros2::newGoalId(), b = nbv::ros2::newGoalId();
  EXPECT_NE(a, b);
  EXPECT_EQ(a[6] >> 4, 4);
  EXPECT_EQ(a[8] >> 6, 2);
  EXPECT_EQ(nbv::ros2::goalId(nbv::ros2::toUuid(a)), a);
  EXPECT_EQ(nbv::ros2::toString(GoalId{}), "00000000-0000-0000-0000-000000000000");
}

GoalId id(std::uint8_t k) {
  GoalId g{};
  g[15] = k;
  return g;
}

TEST(Ros2GoalTable, FollowsTheGoalStateMachine) {
  GoalTable t;
  t.add(id(1), 10);
  EXPECT_EQ(t.status(id(1)), GoalStatus::Accepted);
  EXPECT_EQ(t.status(id(2)), GoalStatus::Unknown);
  EXPECT_THROW(t.set(id(1), GoalStatus::Canceled), std::logic_error) << "canceled only from canceling";
  t.set(id(1), GoalStatus::Executing);
  t.set(id(1), GoalStatus::Succeeded);
  EXPECT_THROW(t.set(id(1), GoalStatus::Aborted), std::logic_error) << "no way out of a terminal state";
  EXPECT_THROW(t.set(id(3), GoalStatus::Executing), std::logic_error);
}

TEST(Ros2GoalTable, CancelNamesGoalsAsRclActionDoes) {
  GoalTable t;
  t.add(id(1), 10);
  t.add(id(2), 20);
  t.add(id(3), 30);
  t.set(id(3), GoalStatus::Executing);
  t.set(id(3), GoalStatus::Succeeded);
  std::vector<std::pair<GoalId, double>> c;
  EXPECT_EQ(t.cancel(id(9), 0, c), CancelCode::UnknownGoalId);
  EXPECT_EQ(t.cancel(id(3), 0, c), CancelCode::GoalTerminated);
  EXPECT_TRUE(c.empty());
  // A zero id with a stamp: every goal accepted at or before it.
  EXPECT_EQ(t.cancel(GoalId{}, 15, c), CancelCode::None);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].first, id(1));
  EXPECT_EQ(t.status(id(1)), GoalStatus::Canceling);
  EXPECT_THROW(t.set(id(1), GoalStatus::Executing), std::logic_error);
  // Zero id and stamp: all that can still be canceled.
  c.clear();
  EXPECT_EQ(t.cancel(GoalId{}, 0, c), CancelCode::None);
  EXPECT_EQ(c.size(), 2u);
  t.set(id(2), GoalStatus::Canceled);
  EXPECT_EQ(t.statusArray()->msg.status_list_._length, 3u);
  EXPECT_EQ(t.statusArray()->msg.status_list_._buffer[1].status_, 5);
}

}  // namespace

// control_msgs/action/FollowJointTrajectory, ros2_control's joint_trajectory_controller's action,
// for ActionServer and ActionClient (nbv/ros2/action.hpp): the node commands it, the simulator
// serves it.
#pragma once

#include "control_msgs/action/FollowJointTrajectory_rpc.h"
#include "nbv/ros2/action.hpp"

namespace nbv::ros2 {

NBV_ROS2_ACTION_TRAITS(FollowJointTrajectoryAction, control_msgs, FollowJointTrajectory);

}  // namespace nbv::ros2

<?xml version="1.0"?>
<package format="2">
  <name>control_msgs</name>
  <version>1.5.2</version>
  <description>
    control_msgs/FollowJointTrajectory only (with control_msgs/JointTolerance), copied from
    control_msgs 1.5.2 (ros-controls/control_msgs, the Noetic release) so that the type names,
    fields and md5sums equal the original (FollowJointTrajectoryAction
    bc4f9b743838566551c0390c65f1a248, Goal 69636787b6ecbde4d61d711979bc7ecb, Result
    493383b18409bfb604b4e26c676401d2) and ros_control's joint_trajectory_controller, ur_robot_driver
    and franka_ros serve what nbv_explorer sends. Debian 12 does not package control_msgs; where a
    ROS distribution does, that one is used instead.
  </description>
  <maintainer email="nbv-explorer@example.com">nbv-explorer maintainers</maintainer>
  <license>BSD</license>
  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>actionlib_msgs</depend>
  <depend>std_msgs</depend>
  <depend>trajectory_msgs</depend>
  <exec_depend>message_runtime</exec_depend>
</package>

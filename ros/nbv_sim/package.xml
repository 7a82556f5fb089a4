<?xml version="1.0"?>
<package format="2">
  <name>nbv_sim</name>
  <version>0.1.0</version>
  <description>
    The nbv-explorer simulator behind ROS topics: a simulated depth camera (PointCloud2 in its
    optical frame), a simulated UR10e-class arm (joint_states, JointTrajectory execution) and the
    ground-truth collision judge, with launch files for the whole exploration loop and an RViz
    config.
  </description>
  <maintainer email="nbv-explorer@example.org">nbv-explorer maintainers</maintainer>
  <license>BSD</license>  <!-- BSD-3-Clause, LICENSE at the repository root -->

  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>actionlib</depend>
  <depend>control_msgs</depend>
  <depend>std_srvs</depend>
  <depend>sensor_msgs</depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>trajectory_msgs</depend>
  <depend>tf2_ros</depend>
  <exec_depend>robot_state_publisher</exec_depend>
  <exec_depend>rviz</exec_depend>
</package>

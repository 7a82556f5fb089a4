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
  <license>BSD-3-Clause</license>  <!-- the repository's LICENSE -->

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
  <!-- The engine's and the simulator's system libraries (rosdep keys; not checked with rosdep here). -->
  <depend>eigen</depend>
  <depend>liboctomap-dev</depend>
  <depend>ompl</depend>
  <depend>liborocos-kdl-dev</depend>
  <depend>urdfdom</depend>
  <depend>yaml-cpp</depend>
  <depend>tbb</depend>
  <depend>nlohmann-json3-dev</depend>
  <depend>spdlog</depend>
  <depend>libssl-dev</depend>
  <depend>assimp</depend>
  <depend>libfcl-dev</depend>
  <depend>libpng-dev</depend>
  <exec_depend>robot_state_publisher</exec_depend>
  <exec_depend>rviz</exec_depend>
</package>

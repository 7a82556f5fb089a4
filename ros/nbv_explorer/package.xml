<?xml version="1.0"?>
<package format="2">
  <name>nbv_explorer</name>
  <version>0.1.0</version>
  <description>
    The nbv-explorer engine over ROS 1: next-best-view exploration with a robot arm and a depth
    camera (PointCloud2 + tf2 in, JointTrajectory out), an Explore action, ~next_best_view,
    ~save_map and ~reset services, RViz markers and an octomap_msgs/Octomap map (docs/ROS.md).
  </description>
  <maintainer email="nbv-explorer@example.com">nbv-explorer maintainers</maintainer>
  <license>BSD-3-Clause</license>  <!-- the repository's LICENSE -->
  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>roscpp</depend>
  <depend>actionlib</depend>
  <depend>actionlib_msgs</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>trajectory_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_eigen</depend>
  <depend>message_filters</depend>
  <depend>octomap_msgs</depend>
  <depend>control_msgs</depend>
  <exec_depend>message_runtime</exec_depend>
</package>

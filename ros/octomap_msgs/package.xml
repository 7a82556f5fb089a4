<?xml version="1.0"?>
<package format="2">
  <name>octomap_msgs</name>
  <version>0.3.5</version>
  <description>
    octomap_msgs/Octomap only, defined from the published octomap_msgs specification so that its
    type name, fields and md5sum (9a45536b45c5e409cd49f04bb2d9999f) equal the original and
    octomap_rviz_plugins / octomap_server tools read what nbv_explorer publishes. Debian 12 does
    not package octomap_msgs; on a ROS distribution that does, use that one instead.
  </description>
  <maintainer email="nbv-explorer@example.com">nbv-explorer maintainers</maintainer>
  <license>BSD-3-Clause</license>  <!-- the repository's LICENSE (upstream octomap_msgs is BSD too) -->
  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>std_msgs</depend>
  <exec_depend>message_runtime</exec_depend>
</package>

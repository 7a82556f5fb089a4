<!-- A real UR10e with a wrist RGB-D camera (docs/ROS.md, "Real robot"). Start the drivers first:
       roslaunch ur_robot_driver ur10e_bringup.launch robot_ip:=<ip>
       roslaunch realsense2_camera rs_camera.launch filters:=pointcloud
     (or any driver publishing a PointCloud2 with its optical frame in tf). This file adds the
     frames the drivers do not know - the robot's place in the world and the camera on the flange
     (hand-eye calibration) - and the explorer with the drivers' topic names.
     Frames (REP-105/REP-103): world -> base_link (UR driver's base, x forward, z up) -> ... ->
     tool0 -> camera_link (driver) -> camera_depth_optical_frame (z forward, x right, y down). -->
<launch>
  <arg name="config_file" default="$(env NBV_DATA_DIR)/configs/default.yaml"/>
  <arg name="volume_min" doc="exploration volume in the world frame, e.g. [0.7, -0.4, 0.4]"/>
  <arg name="volume_max" doc="e.g. [1.3, 0.4, 0.9]"/>
  <!-- where the robot base stands in the world: x y z yaw pitch roll -->
  <arg name="world_to_base" default="0 0 0 0 0 0"/>
  <!-- hand-eye: camera_link in tool0 (x y z yaw pitch roll), from your calibration. The engine's
       own T_F_C (robots/ur10e.yaml camera_mount) must describe the same optical frame. -->
  <arg name="tool0_to_camera" default="0 0 0.07 0 -1.5708 1.5708"/>
  <arg name="cloud" default="/camera/depth/color/points"/>
  <arg name="optical_frame" default="camera_depth_optical_frame"/>
  <!-- ur_robot_driver's default controller (its FollowJointTrajectory action; the speed slider
       scales it, and progress is followed on joint_states, so a slowed or paused arm is no fault);
       arm_controller/follow_joint_trajectory on a plain ros_control setup -->
  <arg name="follow_joint_trajectory_action" default="/scaled_pos_joint_traj_controller/follow_joint_trajectory"/>
  <arg name="velocity_scale" default="0.2" doc="start slow on a real arm"/>
  <arg name="acceleration_scale" default="0.2"/>

  <node pkg="tf2_ros" type="static_transform_publisher" name="world_to_base"
        args="$(arg world_to_base) world base_link"/>
  <node pkg="tf2_ros" type="static_transform_publisher" name="tool0_to_camera"
        args="$(arg tool0_to_camera) tool0 camera_link"/>

  <include file="$(find nbv_explorer)/launch/explorer.launch">
    <arg name="config_file" value="$(arg config_file)"/>
    <arg name="volume_min" value="$(arg volume_min)"/>
    <arg name="volume_max" value="$(arg volume_max)"/>
    <arg name="cloud" value="$(arg cloud)"/>
    <arg name="sensor_frame" value="$(arg optical_frame)"/>
    <arg name="joint_states" value="/joint_states"/>
    <arg name="follow_joint_trajectory_action" value="$(arg follow_joint_trajectory_action)"/>
    <arg name="velocity_scale" value="$(arg velocity_scale)"/>
    <arg name="acceleration_scale" value="$(arg acceleration_scale)"/>
    <arg name="stall_timeout_s" value="10.0"/>
    <arg name="goal_tolerance_rad" value="0.005"/>
  </include>
</launch>

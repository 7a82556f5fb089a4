<!-- nbv_explorer alone (docs/ROS.md): the exploration engine over ROS. Give it a camera
     (cloud: sensor_msgs/PointCloud2, any frame in tf), an arm (joint_states, and a joint trajectory
     controller's FollowJointTrajectory action, or its command topic) and the exploration volume in the world frame. -->
<launch>
  <arg name="config_file" default="$(env NBV_DATA_DIR)/configs/default.yaml"
       doc="engine YAML, the same file `nbv explore --config` takes"/>
  <arg name="robot_file" default="$(env NBV_DATA_DIR)/robots/ur10e.yaml"/>
  <arg name="world_frame" default="world"/>
  <arg name="base_frame" default="base_link"/>
  <arg name="sensor_frame" default="" doc="optical centre frame; empty = the cloud's frame"/>
  <arg name="volume_min" default="[0.7, -0.4, 0.4]"/>
  <arg name="volume_max" default="[1.3, 0.4, 0.9]"/>
  <arg name="cloud" default="cloud"/>
  <arg name="joint_states" default="joint_states"/>
  <arg name="command" default="arm_controller/command"/>
  <arg name="trajectory_interface" default="action" doc="action (FollowJointTrajectory) | topic (command)"/>
  <arg name="follow_joint_trajectory_action" default="arm_controller/follow_joint_trajectory"/>
  <arg name="velocity_scale" default="0.5"/>
  <arg name="acceleration_scale" default="0.5"/>
  <arg name="goal_tolerance_rad" default="0.01"/>
  <arg name="stall_timeout_s" default="10.0" doc="no progress on joint_states for this long = an arm fault"/>
  <arg name="tf_timeout" default="0.5"/>
  <arg name="cloud_timeout" default="3.0"/>
  <arg name="run_dir" default=""/>

  <node pkg="nbv_explorer" type="nbv_explorer" name="nbv_explorer" output="screen" required="true">
    <param name="config_file" value="$(arg config_file)"/>
    <param name="robot_file" value="$(arg robot_file)"/>
    <param name="world_frame" value="$(arg world_frame)"/>
    <param name="base_frame" value="$(arg base_frame)"/>
    <param name="sensor_frame" value="$(arg sensor_frame)"/>
    <rosparam param="exploration_volume/min" subst_value="true">$(arg volume_min)</rosparam>
    <rosparam param="exploration_volume/max" subst_value="true">$(arg volume_max)</rosparam>
    <param name="trajectory_interface" value="$(arg trajectory_interface)"/>
    <param name="follow_joint_trajectory_action" value="$(arg follow_joint_trajectory_action)"/>
    <param name="velocity_scale" value="$(arg velocity_scale)"/>
    <param name="acceleration_scale" value="$(arg acceleration_scale)"/>
    <param name="goal_tolerance_rad" value="$(arg goal_tolerance_rad)"/>
    <param name="stall_timeout_s" value="$(arg stall_timeout_s)"/>
    <param name="tf_timeout" value="$(arg tf_timeout)"/>
    <param name="cloud_timeout" value="$(arg cloud_timeout)"/>
    <param name="run_dir" value="$(arg run_dir)"/>
    <remap from="cloud" to="$(arg cloud)"/>
    <remap from="joint_states" to="$(arg joint_states)"/>
    <remap from="arm_controller/command" to="$(arg command)"/>
  </node>
</launch>

<!-- The simulator alone: nbv_sim (camera, arm, judge) and robot_state_publisher for the arm's tf.
     roslaunch nbv_sim sim.launch scene:=bin_picking
     Relative scene/config paths resolve against the node's working directory ($ROS_HOME): give
     absolute paths or a built-in scene name. See docs/ROS_SIM.md. -->
<launch>
  <arg name="scene" default="shelf_cabinet" doc="built-in scene name or scene file (absolute path)"/>
  <arg name="config_file" default="" doc="run config YAML, as nbv explore --config (empty: defaults)"/>
  <arg name="seed" default="" doc="overrides the config's seed (empty: the config's)"/>
  <arg name="cloud_rate_hz" default="5.0"/>
  <arg name="joint_state_rate_hz" default="50.0"/>
  <arg name="urdf" default="$(env NBV_DATA_DIR)/robots/ur10e.urdf" doc="the scene's robot URDF, for robot_state_publisher"/>
  <!-- failure injection (tests) -->
  <arg name="drop_commands" default="false"/>
  <arg name="nan_clouds" default="false"/>
  <arg name="no_tf" default="false"/>
  <arg name="abort_goals_after_s" default="0.0" doc="FollowJointTrajectory goals aborted after this trajectory time; 0 = never"/>
  <arg name="depth_image" default="" doc="also publish depth/image + depth/camera_info: 16UC1 (mm) or 32FC1 (m)"/>
  <arg name="speed_scaling" default="1.0" doc="trajectory time per second (a UR's speed slider); ~pause holds it"/>

  <param name="robot_description" textfile="$(arg urdf)"/>
  <!-- Faster than joint_states so it never throttles one: every joint_states stamp, and so every
       cloud's stamp, has its own tf. -->
  <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher">
    <param name="publish_frequency" value="$(eval 2.0 * float(arg('joint_state_rate_hz')))"/>
  </node>

  <node pkg="nbv_sim" type="nbv_sim" name="nbv_sim" output="screen" required="true">
    <param name="scene" value="$(arg scene)"/>
    <param name="config_file" value="$(arg config_file)"/>
    <param name="seed" value="$(arg seed)" type="str" unless="$(eval arg('seed') == '')"/>
    <param name="cloud_rate_hz" value="$(arg cloud_rate_hz)"/>
    <param name="joint_state_rate_hz" value="$(arg joint_state_rate_hz)"/>
    <param name="drop_commands" value="$(arg drop_commands)"/>
    <param name="nan_clouds" value="$(arg nan_clouds)"/>
    <param name="no_tf" value="$(arg no_tf)"/>
    <param name="abort_goals_after_s" value="$(arg abort_goals_after_s)"/>
    <param name="speed_scaling" value="$(arg speed_scaling)"/>
    <param name="depth_image" value="$(arg depth_image)"/>
  </node>
</launch>

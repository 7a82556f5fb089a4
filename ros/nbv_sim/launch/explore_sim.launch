<!-- The whole loop with no robot: the simulator (sim.launch) and the explorer node
     (nbv_explorer's explorer.launch), optionally RViz.
       roslaunch nbv_sim explore_sim.launch scene:=$(pwd)/scenes/bin_picking.yaml rviz:=true
     then send an Explore goal to /nbv_explorer/explore (docs/ROS.md). Both nodes read the same
     run config, so camera, noise and robot agree; the explorer gets the scene's exploration
     volume from the scene file itself (below). -->
<launch>
  <arg name="scene" default="$(env NBV_DATA_DIR)/scenes/shelf_cabinet.yaml" doc="scene FILE (absolute path)"/>
  <arg name="config_file" default="$(env NBV_DATA_DIR)/configs/default.yaml"
       doc="run config YAML, as nbv explore --config"/>
  <arg name="seed" default="" doc="the simulator's seed override (the explorer's seed is the config's)"/>
  <arg name="cloud_rate_hz" default="5.0"/>
  <arg name="rviz" default="false"/>
  <arg name="drop_commands" default="false"/>
  <arg name="nan_clouds" default="false"/>
  <arg name="no_tf" default="false"/>

  <include file="$(find nbv_sim)/launch/sim.launch">
    <arg name="scene" value="$(arg scene)"/>
    <arg name="config_file" value="$(arg config_file)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="cloud_rate_hz" value="$(arg cloud_rate_hz)"/>
    <arg name="drop_commands" value="$(arg drop_commands)"/>
    <arg name="nan_clouds" value="$(arg nan_clouds)"/>
    <arg name="no_tf" value="$(arg no_tf)"/>
  </include>

  <!-- cloud, joint_states and arm_controller/command are the simulator's names already; the
       cloud's frame is the optical frame, so sensor_frame stays empty. -->
  <include file="$(find nbv_explorer)/launch/explorer.launch">
    <arg name="config_file" value="$(arg config_file)"/>
    <arg name="world_frame" value="world"/>
  </include>
  <!-- The scene file's keys under the explorer's namespace, after explorer.launch so its
       exploration_volume replaces the launch file's default: the explorer reads only
       ~exploration_volume/{min,max} of them (name, robot, primitives stay unused). -->
  <rosparam command="load" file="$(arg scene)" ns="nbv_explorer"/>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find nbv_sim)/rviz/explore.rviz"/>
</launch>

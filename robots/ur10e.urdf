<?xml version="1.0"?>
<!-- UR10e-class 6-DOF arm built from the published UR10e DH parameters
     (d1=0.1807, a2=-0.6127, a3=-0.57155, d4=0.17415, d5=0.11985, d6=0.11655; alpha = pi/2,0,0,pi/2,-pi/2,0).
     Frame layout follows the public ur_description URDF: base_link_inertia is the DH base frame,
     rotated by pi about z from base_link, so at q = 0 the arm is stretched out along +x of base_link.
     wrist_3_link and tool0 coincide with DH frame 6 (z out of the flange).
     Collision geometry is deliberately simple: one primitive per link. Cylinders are treated as
     capsules by nbv::robot (radius added at both ends), so lengths below are cap-centre distances.
     The camera body (a box) is attached to tool0; the camera optical frame itself is the hand-eye
     transform in ur10e.yaml. See docs/ROBOT.md. -->
<robot name="ur10e">
  <link name="base_link">
    <collision>
      <!-- base flange and joint-1 housing below the shoulder; kept low enough that the upper-arm
           tube (0.176 m beside the joint-1 axis) clears it in every configuration -->
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><box size="0.19 0.19 0.09"/></geometry>
    </collision>
  </link>
  <link name="base_link_inertia"/>
  <link name="shoulder_link">
    <!-- vertical housing of joints 1 and 2, centred on the shoulder-lift axis -->
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.09" length="0.06"/></geometry>
    </collision>
  </link>
  <link name="upper_arm_link">
    <!-- tube from the shoulder to the elbow, offset 0.176 m along the joint-2 axis -->
    <collision>
      <origin xyz="-0.30635 0 0.176" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.075" length="0.6127"/></geometry>
    </collision>
  </link>
  <link name="forearm_link">
    <!-- tube from the elbow to wrist 1, offset 0.04 m along the elbow axis -->
    <collision>
      <origin xyz="-0.285775 0 0.04" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.06" length="0.57155"/></geometry>
    </collision>
  </link>
  <link name="wrist_1_link">
    <collision>
      <origin xyz="0 0 -0.04" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.1"/></geometry>
    </collision>
  </link>
  <link name="wrist_2_link">
    <collision>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.06"/></geometry>
    </collision>
  </link>
  <link name="wrist_3_link">
    <collision>
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.02"/></geometry>
    </collision>
  </link>
  <link name="flange"/>
  <link name="tool0">
    <!-- depth camera body in front of the flange; the optical frame is at z = 0.07 (ur10e.yaml) -->
    <collision>
      <origin xyz="0 0 0.035" rpy="0 0 0"/>
      <geometry><box size="0.1 0.04 0.06"/></geometry>
    </collision>
  </link>

  <joint name="base_link-base_link_inertia" type="fixed">
    <parent link="base_link"/>
    <child link="base_link_inertia"/>
    <origin xyz="0 0 0" rpy="0 0 3.141592653589793"/>
  </joint>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link_inertia"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0.1807" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="330" velocity="2.0944"/>
  </joint>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="330" velocity="2.0944"/>
  </joint>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="-0.6127 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="150" velocity="3.1416"/>
  </joint>
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin xyz="-0.57155 0 0.17415" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="56" velocity="3.1416"/>
  </joint>
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0 -0.11985 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="56" velocity="3.1416"/>
  </joint>
  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin xyz="0 0.11655 0" rpy="1.5707963267948966 3.141592653589793 3.141592653589793"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="56" velocity="3.1416"/>
  </joint>
  <joint name="wrist_3-flange" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="flange"/>
    <origin xyz="0 0 0" rpy="0 -1.5707963267948966 -1.5707963267948966"/>
  </joint>
  <joint name="flange-tool0" type="fixed">
    <parent link="flange"/>
    <child link="tool0"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 1.5707963267948966"/>
  </joint>
</robot>

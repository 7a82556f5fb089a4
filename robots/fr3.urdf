<?xml version="1.0"?>
<!-- FR3-class 7-DOF arm (Franka Research 3) built from the manufacturer's published kinematics:
     Craig's modified DH (a, d, alpha) = (0, 0.333, 0), (0, 0, -pi/2), (0, 0.316, pi/2), (0.0825, 0, pi/2),
     (-0.0825, 0.384, -pi/2), (0, 0, pi/2), (0.088, 0, pi/2), flange d = 0.107, and the FR3 joint
     position and velocity limits (Franka's robot and interface specifications; the same joint
     origins as franka_description's fr3 URDF). Link names follow franka_description
     (fr3_link0 .. fr3_link8, fr3_link8 = the flange).
     Collision geometry: one mesh per link (robots/meshes/fr3, written for the project by
     scripts/make_fr3_meshes.py, not the manufacturer's), which nbv::robot covers with capsules,
     and the depth camera's body as a box on the flange; the camera optical frame is the hand-eye
     transform in fr3.yaml. See docs/ROBOT.md. -->
<robot name="fr3">
  <link name="fr3_link0">
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="meshes/fr3/link0.obj"/></geometry></collision>
  </link>
  <link name="fr3_link1">
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="meshes/fr3/link1.obj"/></geometry></collision>
  </link>
  <link name="fr3_link2">
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="meshes/fr3/link2.obj"/></geometry></collision>
  </link>
  <link name="fr3_link3">
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="meshes/fr3/link3.obj"/></geometry></collision>
  </link>
  <link name="fr3_link4">
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="meshes/fr3/link4.obj"/></geometry></collision>
  </link>
  <link name="fr3_link5">
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="meshes/fr3/link5.obj"/></geometry></collision>
  </link>
  <link name="fr3_link6">
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="meshes/fr3/link6.obj"/></geometry></collision>
  </link>
  <link name="fr3_link7">
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="meshes/fr3/link7.obj"/></geometry></collision>
  </link>
  <link name="fr3_link8">
    <!-- depth camera body in front of the flange; the optical frame is at z = 0.07 (fr3.yaml) -->
    <collision>
      <origin xyz="0 0 0.035" rpy="0 0 0"/>
      <geometry><box size="0.1 0.04 0.06"/></geometry>
    </collision>
  </link>
  <joint name="fr3_joint1" type="revolute">
    <parent link="fr3_link0"/>
    <child link="fr3_link1"/>
    <origin xyz="0 0 0.333" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.7437" upper="2.7437" effort="87" velocity="2.62"/>
  </joint>
  <joint name="fr3_joint2" type="revolute">
    <parent link="fr3_link1"/>
    <child link="fr3_link2"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7837" upper="1.7837" effort="87" velocity="2.62"/>
  </joint>
  <joint name="fr3_joint3" type="revolute">
    <parent link="fr3_link2"/>
    <child link="fr3_link3"/>
    <origin xyz="0 -0.316 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9007" upper="2.9007" effort="87" velocity="2.62"/>
  </joint>
  <joint name="fr3_joint4" type="revolute">
    <parent link="fr3_link3"/>
    <child link="fr3_link4"/>
    <origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0421" upper="-0.1518" effort="87" velocity="2.62"/>
  </joint>
  <joint name="fr3_joint5" type="revolute">
    <parent link="fr3_link4"/>
    <child link="fr3_link5"/>
    <origin xyz="-0.0825 0.384 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8065" upper="2.8065" effort="12" velocity="5.26"/>
  </joint>
  <joint name="fr3_joint6" type="revolute">
    <parent link="fr3_link5"/>
    <child link="fr3_link6"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.5445" upper="4.5169" effort="12" velocity="4.18"/>
  </joint>
  <joint name="fr3_joint7" type="revolute">
    <parent link="fr3_link6"/>
    <child link="fr3_link7"/>
    <origin xyz="0.088 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0159" upper="3.0159" effort="12" velocity="5.26"/>
  </joint>
  <joint name="fr3_joint8" type="fixed">
    <parent link="fr3_link7"/>
    <child link="fr3_link8"/>
    <origin xyz="0 0 0.107" rpy="0 0 0"/>
  </joint>
</robot>

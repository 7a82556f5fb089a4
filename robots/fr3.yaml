# FR3-class 7-DOF arm (Franka Research 3) with a depth camera on the flange. See docs/ROBOT.md.
urdf: fr3.urdf            # relative to this file
base_link: fr3_link0      # chain root; the scene's robot base pose T_W_B places this frame
tip_link: fr3_link8       # the flange F (z out of the flange, 0.107 m beyond joint 7)
# Hand-eye transform T_F_C: camera optical frame (z forward, x right, y down) in the flange frame.
camera_mount:
  position: [0.0, 0.0, 0.07]
  rpy_deg: [0.0, 0.0, 0.0]
# A redundant arm: numerical IK (KDL) seeded from the current joints, then restarts; the nearest
# of the solutions found wins (docs/ROBOT.md, Inverse kinematics).
kinematics:
  ik: kdl
# Joint acceleration limits (rad/s^2): libfranka's kMaxJointAcceleration (rate_limiting.h); a URDF has none.
joint_limits:
  fr3_joint1: {acceleration: 15.0}
  fr3_joint2: {acceleration: 7.5}
  fr3_joint3: {acceleration: 10.0}
  fr3_joint4: {acceleration: 12.5}
  fr3_joint5: {acceleration: 15.0}
  fr3_joint6: {acceleration: 20.0}
  fr3_joint7: {acceleration: 20.0}

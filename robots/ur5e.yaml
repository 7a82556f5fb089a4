# UR5e-class arm with a depth camera on the tool flange. See docs/ROBOT.md.
urdf: ur5e.urdf          # relative to this file
base_link: base_link      # chain root; the scene's robot base pose T_W_B places this frame
tip_link: tool0           # tool flange F (DH frame 6, z out of the flange)
# Hand-eye transform T_F_C: camera optical frame (z forward, x right, y down) in the flange frame.
# Either rpy_deg: [roll, pitch, yaw] (fixed-axis x-y-z, as in URDF) or quaternion: [w, x, y, z].
camera_mount:
  position: [0.0, 0.0, 0.07]
  rpy_deg: [0.0, 0.0, 0.0]
# Inverse kinematics: ur = closed form for UR-type arms (all 8 branches, nearest to the current
# joints wins), kdl = numerical (any arm). For ur, RobotModel checks at load that
# base_link_to_dh0 * DH(q) * dh6_to_tip equals the URDF chain base_link..tip_link to 1e-9.
kinematics:
  ik: ur
  dh: {d1: 0.1625, a2: -0.425, a3: -0.3922, d4: 0.1333, d5: 0.0997, d6: 0.0996}  # metres, UR5e
  base_link_to_dh0: {position: [0, 0, 0], rpy_deg: [0, 0, 180]}  # base_link_inertia (ur_description)
  dh6_to_tip: {position: [0, 0, 0], rpy_deg: [0, 0, 0]}          # tool0 = DH frame 6
# Joint acceleration limits (rad/s^2) for time-parameterising paths (nbv::trajectory, docs/ROS.md).
# A URDF has none, and a UR arm has no acceleration limit of its own (only torques): these are
# ur_moveit_config's conservative joint_limits.yaml values. A `velocity:` here would tighten the
# URDF's.
joint_limits:
  shoulder_pan_joint: {acceleration: 5.0}
  shoulder_lift_joint: {acceleration: 5.0}
  elbow_joint: {acceleration: 5.0}
  wrist_1_joint: {acceleration: 5.0}
  wrist_2_joint: {acceleration: 5.0}
  wrist_3_joint: {acceleration: 5.0}

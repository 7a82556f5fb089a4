# UR10e-class arm with a depth camera on the tool flange. See docs/ROBOT.md.
urdf: ur10e.urdf          # relative to this file
base_link: base_link      # chain root; the scene's robot base pose T_W_B places this frame
tip_link: tool0           # tool flange F (DH frame 6, z out of the flange)
# Hand-eye transform T_F_C: camera optical frame (z forward, x right, y down) in the flange frame.
# Either rpy_deg: [roll, pitch, yaw] (fixed-axis x-y-z, as in URDF) or quaternion: [w, x, y, z].
camera_mount:
  position: [0.0, 0.0, 0.07]
  rpy_deg: [0.0, 0.0, 0.0]

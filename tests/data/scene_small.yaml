# A small scene for the end-to-end test: a table with a box and a can, in a small room.
name: small_table
description: table with a box and a can (integration test)

robot:
  file: robots/ur10e.yaml
  position: [0, 0, 0]
  rpy_deg: [0, 0, 0]
  start_joints: [0.0, -2.0, 1.05, -1.6, -1.5708, 0.0]

# 0.6 x 0.8 x 0.5 m = 0.24 m^3
exploration_volume:
  min: [0.7, -0.4, 0.4]
  max: [1.3, 0.4, 0.9]

primitives:
  - {name: floor, type: box, size_m: [3.0, 2.4, 0.02], position: [0.5, 0.0, -0.01]}
  - {name: wall_back, type: box, size_m: [0.04, 2.4, 1.6], position: [1.75, 0.0, 0.8]}
  - {name: wall_left, type: box, size_m: [3.0, 0.04, 1.6], position: [0.5, 1.2, 0.8]}
  - {name: wall_right, type: box, size_m: [3.0, 0.04, 1.6], position: [0.5, -1.2, 0.8]}
  - {name: table_top, type: box, size_m: [0.6, 0.8, 0.04], position: [1.0, 0.0, 0.42]}
  - {name: table_leg_1, type: box, size_m: [0.04, 0.04, 0.4], position: [0.75, -0.35, 0.2]}
  - {name: table_leg_2, type: box, size_m: [0.04, 0.04, 0.4], position: [0.75, 0.35, 0.2]}
  - {name: table_leg_3, type: box, size_m: [0.04, 0.04, 0.4], position: [1.25, -0.35, 0.2]}
  - {name: table_leg_4, type: box, size_m: [0.04, 0.04, 0.4], position: [1.25, 0.35, 0.2]}
  - {name: box, type: box, size_m: [0.2, 0.15, 0.2], position: [1.05, -0.12, 0.54]}
  - {name: can, type: cylinder, radius_m: 0.05, height_m: 0.15, position: [0.95, 0.18, 0.515]}

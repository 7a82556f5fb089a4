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
  # The room: a lab has walls within the sensor's range, and a ray that returns nothing carves
  # no free space (OctoMap inserts points, not misses), so without a background the air above and
  # behind the objects would stay unknown however often it is looked at. Walls stand inside the
  # point-cloud filter volume (side x 2 of the exploration volume's, about its centre) so their
  # points are kept: a back wall at x = 1.530, 1.10 m tall. No side walls or ceiling: what the
  # map never sees counts as free for the planner outside the exploration volume, so unseen walls
  # within the arm's reach would be traps; the floor under the arm is the mounting plane.
  - {name: floor, type: box, size_m: [2.60, 1.50, 0.02], position: [0.250, 0.0, -0.01]}
  - {name: wall_back, type: box, size_m: [0.04, 1.50, 1.10], position: [1.530, 0.0, 0.550]}
  - {name: table_top, type: box, size_m: [0.6, 0.8, 0.04], position: [1.0, 0.0, 0.42]}
  - {name: table_leg_1, type: box, size_m: [0.04, 0.04, 0.4], position: [0.75, -0.35, 0.2]}
  - {name: table_leg_2, type: box, size_m: [0.04, 0.04, 0.4], position: [0.75, 0.35, 0.2]}
  - {name: table_leg_3, type: box, size_m: [0.04, 0.04, 0.4], position: [1.25, -0.35, 0.2]}
  - {name: table_leg_4, type: box, size_m: [0.04, 0.04, 0.4], position: [1.25, 0.35, 0.2]}
  - {name: box, type: box, size_m: [0.2, 0.15, 0.2], position: [1.05, -0.12, 0.54]}
  - {name: can, type: cylinder, radius_m: 0.05, height_m: 0.15, position: [0.95, 0.18, 0.515]}

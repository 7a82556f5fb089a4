# A real cell (issue 21): bin_picking's parts, bins and tray on a table, with the cell's walls
# where a real cell has them, 3.5-4 m from the exploration volume's centre: beyond the point-cloud
# filter volume (side x 2 of the exploration volume's about its centre: x -0.05-1.95,
# y -1.2-1.2, z -0.5-1.5 m) and mostly beyond the camera's 3.5 m range. Behind the objects the
# camera sees the floor and, from some poses, a far wall; the air above and around the table has
# no surface behind it inside the filter volume. World frame: robot base at the origin, x forward,
# z up.
name: open_cell
description: bin_picking's parts on a table in an open cell, walls 3.5-4 m away (beyond the filter volume)

robot:
  file: robots/ur10e.yaml
  position: [0, 0, 0]
  rpy_deg: [0, 0, 0]
  # bin_picking's start: the camera at about (0.50, 0.17, 1.19) m, 54 degrees down onto the table.
  start_joints: [0.0, -1.6, 0.6, -1.2, -1.5708, 0.0]

# 1.0 x 1.2 x 1.0 m = 1.2 m^3 around the table (bin_picking's).
exploration_volume:
  min: [0.45, -0.6, 0.0]
  max: [1.45, 0.6, 1.0]

meshes:
  # Bottle lying in bin B along -y (rolled 90 degrees about x).
  - name: bin_b_bottle
    file: meshes/bottle.obj
    position: [1.0, 0.30, 0.647]
    rpy_deg: [90, 0, 0]

primitives:
  # The cell: walls 2.5 m tall with inner faces 4.0 m (back, x = 4.95), 3.5 m (left, y = 3.5) and
  # 3.7 m (right, y = -3.7) from the volume's centre, all beyond the arm's 1.62 m reach (unseen
  # space outside the exploration volume is free for the planner, so an unseen wall within reach
  # would be a trap); the floor reaches them, and 3 m behind the robot.
  - {name: floor, type: box, size_m: [7.95, 7.20, 0.02], position: [0.975, -0.1, -0.01]}
  - {name: wall_back, type: box, size_m: [0.04, 7.20, 2.5], position: [4.970, -0.1, 1.25]}
  - {name: wall_left, type: box, size_m: [7.95, 0.04, 2.5], position: [0.975, 3.52, 1.25]}
  - {name: wall_right, type: box, size_m: [7.95, 0.04, 2.5], position: [0.975, -3.72, 1.25]}

  # Table: top surface at z = 0.6.
  - {name: table_top, type: box, size_m: [0.7, 1.0, 0.04], position: [0.95, 0.0, 0.58]}
  - {name: table_leg_1, type: box, size_m: [0.05, 0.05, 0.56], position: [0.65, -0.45, 0.28]}
  - {name: table_leg_2, type: box, size_m: [0.05, 0.05, 0.56], position: [0.65, 0.45, 0.28]}
  - {name: table_leg_3, type: box, size_m: [0.05, 0.05, 0.56], position: [1.25, -0.45, 0.28]}
  - {name: table_leg_4, type: box, size_m: [0.05, 0.05, 0.56], position: [1.25, 0.45, 0.28]}

  # Bin A (inner floor at z = 0.612) with a lying cylinder, a block and a ball.
  - {name: bin_a, type: open_box, size_m: [0.40, 0.30, 0.18], wall_thickness_m: 0.012, position: [0.85, -0.22, 0.69]}
  - {name: bin_a_shaft, type: cylinder, radius_m: 0.03, height_m: 0.1, position: [0.80, -0.25, 0.642], rpy_deg: [90, 0, 30]}
  - {name: bin_a_block, type: box, size_m: [0.08, 0.05, 0.04], position: [0.94, -0.18, 0.632], rpy_deg: [0, 0, 25]}
  - {name: bin_a_ball, type: sphere, radius_m: 0.035, position: [0.76, -0.14, 0.647]}

  # Bin B (inner floor at z = 0.612) with the bottle (above), a small cone and a block.
  - {name: bin_b, type: open_box, size_m: [0.35, 0.35, 0.15], wall_thickness_m: 0.012, position: [1.0, 0.22, 0.675]}
  - {name: bin_b_cone, type: cone, radius_m: 0.03, height_m: 0.06, position: [0.91, 0.32, 0.642]}
  - {name: bin_b_block, type: box, size_m: [0.1, 0.06, 0.05], position: [1.09, 0.12, 0.637], rpy_deg: [0, 0, -40]}

  # Hexagonal tray with a floor, one ball inside.
  - name: hex_tray
    type: open_prism
    base_m: [[0.12, 0.0], [0.06, 0.104], [-0.06, 0.104], [-0.12, 0.0], [-0.06, -0.104], [0.06, -0.104]]
    height_m: 0.1
    wall_thickness_m: 0.01
    bottom_thickness_m: 0.01
    position: [1.17, -0.22, 0.65]
  - {name: hex_tray_ball, type: sphere, radius_m: 0.03, position: [1.17, -0.22, 0.64]}

# bin_picking (scenes/bin_picking.yaml) with the FR3-class 7-DOF arm (robots/fr3.yaml) instead of the UR10e.
# Industrial scenario of Santos et al. 2020 (sec. 4.3, FASTEN): parts lying in open containers on
# a table, to be unveiled for bin picking. World frame: robot base at the origin, x forward, z up.
name: bin_picking_fr3
description: parts inside open bins and a hexagonal tray on a table (paper sec. 4.3)

robot:
  file: robots/fr3.yaml
  position: [0, 0, 0]
  rpy_deg: [0, 0, 0]
  # Camera at (0.30, 0, 0.90) m looking along +x, 30 degrees down, image x = world -y.
  start_joints: [-0.027974, -0.761133, 0.008856, -1.699203, 0.023736, 1.985190, 1.555747]

# 1.0 x 1.2 x 1.0 m = 1.2 m^3 around the table.
exploration_volume:
  min: [0.45, -0.6, 0.0]
  max: [1.45, 0.6, 1.0]

meshes:
  # Bottle lying in bin B along -y (rolled 90 degrees about x).
  - name: bin_b_bottle
    file: ../meshes/bottle.obj
    position: [1.0, 0.30, 0.647]
    rpy_deg: [90, 0, 0]

primitives:
  # The room: a lab has walls within the sensor's range, and a ray that returns nothing carves
  # no free space (OctoMap inserts points, not misses), so without a background the air above and
  # behind the objects would stay unknown however often it is looked at. Walls stand inside the
  # point-cloud filter volume (side x 2 of the exploration volume's, about its centre) so their
  # points are kept: a back wall at x = 1.880, 1.45 m tall. No side walls or ceiling: what the
  # map never sees counts as free for the planner outside the exploration volume, so unseen walls
  # within the arm's reach would be traps; the floor under the arm is the mounting plane.
  - {name: floor, type: box, size_m: [3.40, 2.30, 0.02], position: [0.200, 0.0, -0.01]}
  - {name: wall_back, type: box, size_m: [0.04, 2.30, 1.45], position: [1.880, 0.0, 0.725]}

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

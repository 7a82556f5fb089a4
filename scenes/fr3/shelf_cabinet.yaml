# shelf_cabinet (scenes/shelf_cabinet.yaml) with the FR3-class 7-DOF arm (robots/fr3.yaml) instead of the UR10e.
# Test scenario 1 of Santos et al. 2020 (sec. 4.1): a cabinet with three drawers, the top one
# semi-open with an object inside, a shelf behind it with objects on its boards, and a traffic cone.
# World frame: on the floor under the robot base (which stands 0.3 m up), x forward (towards the scene), z up; metres.
name: shelf_cabinet_fr3
description: cabinet with a semi-open drawer, a shelf behind it, a traffic cone (paper sec. 4.1)

robot:
  file: robots/fr3.yaml
  # On a 0.3 m pedestal, as an FR3 stands on a table: its reach shell (1.27 m about the base) then
  # reaches 0.11 m past the volume's top face (docs/ROBOT.md, Where the arm stands: measured).
  position: [0, 0, 0.3]
  rpy_deg: [0, 0, 0]
  # Camera at (0.30, 0, 1.20) m looking along +x, 30 degrees down, image x = world -y.
  start_joints: [-0.027974, -0.761133, 0.008856, -1.699203, 0.023736, 1.985190, 1.555747]

# 1.5 x 1.75 x 1.345 m = 3.531 m^3 (the paper's Table 1 volume for this scenario).
exploration_volume:
  min: [0.5, -0.875, 0.0]
  max: [2.0, 0.875, 1.345]

meshes:
  - name: shelf_bottle
    file: ../meshes/bottle.obj
    position: [1.62, -0.50, 0.46]

primitives:
  # The FR3's pedestal: 0.3 m under its base (link0's footprint is 0.22 x 0.18 m).
  - {name: pedestal, type: box, size_m: [0.32, 0.26, 0.30], position: [-0.02, 0.0, 0.15]}
  # The room: a lab has walls within the sensor's range, and a ray that returns nothing carves
  # no free space (OctoMap inserts points, not misses), so without a background the air above and
  # behind the objects would stay unknown however often it is looked at. Walls stand inside the
  # point-cloud filter volume (side x 2 of the exploration volume's, about its centre) so their
  # points are kept: a back wall at x = 2.680, 1.97 m tall. No side walls or ceiling: what the
  # map never sees counts as free for the planner outside the exploration volume, so unseen walls
  # within the arm's reach would be traps; the floor under the arm is the mounting plane.
  - {name: floor, type: box, size_m: [4.40, 3.40, 0.02], position: [0.500, 0.0, -0.01]}
  - {name: wall_back, type: box, size_m: [0.04, 3.40, 1.97], position: [2.680, 0.0, 0.984]}
  # Side walls and a ceiling beyond the arm's reach (1.62 m from the base): safe though unseen.
  - {name: wall_left, type: box, size_m: [2.90, 0.04, 1.97], position: [1.240, 1.700, 0.985]}
  - {name: wall_right, type: box, size_m: [2.90, 0.04, 1.97], position: [1.240, -1.700, 0.985]}
  - {name: ceiling, type: box, size_m: [2.90, 3.44, 0.02], position: [1.240, 0.0, 1.980]}

  # Cabinet: front face at x = 0.85, 0.5 deep, 0.6 wide, 0.8 tall.
  - {name: cabinet_side_left, type: box, size_m: [0.5, 0.02, 0.8], position: [1.10, -0.74, 0.40]}
  - {name: cabinet_side_right, type: box, size_m: [0.5, 0.02, 0.8], position: [1.10, -0.16, 0.40]}
  - {name: cabinet_top, type: box, size_m: [0.5, 0.6, 0.02], position: [1.10, -0.45, 0.79]}
  - {name: cabinet_plinth, type: box, size_m: [0.5, 0.56, 0.05], position: [1.10, -0.45, 0.025]}
  - {name: cabinet_back, type: box, size_m: [0.02, 0.56, 0.73], position: [1.34, -0.45, 0.415]}
  - {name: drawer_bottom, type: box, size_m: [0.47, 0.56, 0.22], position: [1.085, -0.45, 0.165]}
  - {name: drawer_middle, type: box, size_m: [0.47, 0.56, 0.22], position: [1.085, -0.45, 0.395]}
  # Top drawer pulled out by 0.25 m: an open box behind its front panel.
  - name: drawer_top_body
    type: open_box
    size_m: [0.45, 0.54, 0.2]
    wall_thickness_m: 0.015
    position: [0.845, -0.45, 0.62]
  - {name: drawer_top_front, type: box, size_m: [0.02, 0.56, 0.24], position: [0.61, -0.45, 0.64]}
  - name: drawer_top_handle
    type: cylinder
    radius_m: 0.012
    height_m: 0.2
    position: [0.585, -0.45, 0.68]
    rpy_deg: [90, 0, 0]
  - {name: drawer_mug, type: cylinder, radius_m: 0.045, height_m: 0.1, position: [0.80, -0.50, 0.585]}
  - {name: drawer_box, type: box, size_m: [0.08, 0.12, 0.05], position: [0.95, -0.38, 0.56]}

  # Shelf behind the cabinet: x 1.50-1.85, y -0.85-0.45, 1.25 tall, four boards.
  - {name: shelf_side_a, type: box, size_m: [0.35, 0.02, 1.25], position: [1.675, -0.84, 0.625]}
  - {name: shelf_side_b, type: box, size_m: [0.35, 0.02, 1.25], position: [1.675, 0.44, 0.625]}
  - {name: shelf_back, type: box, size_m: [0.02, 1.26, 1.25], position: [1.84, -0.20, 0.625]}
  - {name: shelf_board_0, type: box, size_m: [0.33, 1.26, 0.02], position: [1.665, -0.20, 0.10]}
  - {name: shelf_board_1, type: box, size_m: [0.33, 1.26, 0.02], position: [1.665, -0.20, 0.45]}
  - {name: shelf_board_2, type: box, size_m: [0.33, 1.26, 0.02], position: [1.665, -0.20, 0.80]}
  - {name: shelf_board_3, type: box, size_m: [0.33, 1.26, 0.02], position: [1.665, -0.20, 1.15]}
  - {name: shelf_pot, type: cylinder, radius_m: 0.1, height_m: 0.2, position: [1.66, -0.45, 0.21]}
  - {name: shelf_carton, type: box, size_m: [0.15, 0.25, 0.2], position: [1.65, 0.10, 0.56]}
  - {name: shelf_ball, type: sphere, radius_m: 0.08, position: [1.62, -0.20, 0.89]}
  - {name: shelf_can, type: cylinder, radius_m: 0.06, height_m: 0.25, position: [1.63, 0.25, 0.935]}
  - {name: shelf_case, type: box, size_m: [0.2, 0.3, 0.12], position: [1.65, -0.60, 0.87], rpy_deg: [0, 0, 20]}
  - {name: shelf_top_box, type: box, size_m: [0.25, 0.2, 0.15], position: [1.65, -0.10, 1.235]}

  # Traffic cone on its square foot, right of the cabinet.
  - {name: cone_foot, type: box, size_m: [0.36, 0.36, 0.03], position: [1.10, 0.45, 0.015]}
  - {name: traffic_cone, type: cone, radius_m: 0.14, height_m: 0.55, position: [1.10, 0.45, 0.305]}

# Generated from scenes/shelf_cabinet.yaml by hand for issue 21: the same objects, the room moved out.
# Test scenario 1 of Santos et al. 2020 (sec. 4.1): a cabinet with three drawers, the top one
# semi-open with an object inside, a shelf behind it with objects on its boards, and a traffic cone.
# World frame: robot base at the origin, x forward (towards the scene), z up; metres.
name: shelf_cabinet_far_walls
description: shelf_cabinet with its room walls and ceiling just beyond the point-cloud filter volume (issue 21)

robot:
  file: robots/ur10e.yaml
  position: [0, 0, 0]
  rpy_deg: [0, 0, 0]
  # Camera at about (0.30, 0.17, 1.20) m looking along +x, 34 degrees down.
  start_joints: [0.0, -2.0, 1.05, -1.6, -1.5708, 0.0]

# 1.5 x 1.75 x 1.345 m = 3.531 m^3 (the paper's Table 1 volume for this scenario).
exploration_volume:
  min: [0.5, -0.875, 0.0]
  max: [2.0, 0.875, 1.345]

meshes:
  - name: shelf_bottle
    file: ../../../../scenes/meshes/bottle.obj
    position: [1.62, -0.50, 0.46]

primitives:
  # The room moved out (issue 21): the back wall, the side walls and the ceiling stand just
  # beyond the point-cloud filter volume (filter_scale 2: x <= 2.75, |y| <= 1.75, z <= 2.0175),
  # as a real cell's background does; the floor is inside it and reaches the walls.
  - {name: floor, type: box, size_m: [5.00, 4.64, 0.02], position: [0.800, 0.0, -0.01]}
  - {name: wall_back, type: box, size_m: [0.04, 4.64, 2.47], position: [3.280, 0.0, 1.235]}
  - {name: wall_left, type: box, size_m: [3.60, 0.04, 2.47], position: [1.550, 2.300, 1.235]}
  - {name: wall_right, type: box, size_m: [3.60, 0.04, 2.47], position: [1.550, -2.300, 1.235]}
  - {name: ceiling, type: box, size_m: [3.60, 4.64, 0.02], position: [1.550, 0.0, 2.480]}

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

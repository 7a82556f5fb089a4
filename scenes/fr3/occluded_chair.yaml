# occluded_chair (scenes/occluded_chair.yaml) with the FR3-class 7-DOF arm (robots/fr3.yaml) instead of the UR10e.
# Test scenario 2 of Santos et al. 2020 (sec. 4.2): a chair hidden behind a tall hollow obstacle with
# a triangular base, open only at the top. The obstacle is taller than the camera can look over from
# any reachable pose, and its front edge is 0.6 m from the robot base, so a planner that ignores
# collisions would drive the arm into it. World frame: robot base at the origin, x forward, z up.
name: occluded_chair_fr3
description: chair behind a tall hollow triangular obstacle open at the top (paper sec. 4.2)

robot:
  file: robots/fr3.yaml
  position: [0, 0, 0]
  rpy_deg: [0, 0, 0]
  # Camera at (0.30, 0, 0.90) m looking along +x, 30 degrees down, image x = world -y.
  start_joints: [-0.027974, -0.761133, 0.008856, -1.699203, 0.023736, 1.985190, 1.555747]

# 1.4 x 1.2 x 1.274 m = 2.140 m^3 (the paper's Table 1 volume for this scenario).
exploration_volume:
  min: [0.5, -0.6, 0.0]
  max: [1.9, 0.6, 1.274]

primitives:
  # The room: a lab has walls within the sensor's range, and a ray that returns nothing carves
  # no free space (OctoMap inserts points, not misses), so without a background the air above and
  # behind the objects would stay unknown however often it is looked at. Walls stand inside the
  # point-cloud filter volume (side x 2 of the exploration volume's, about its centre) so their
  # points are kept: a back wall at x = 2.530, 1.86 m tall. No side walls or ceiling: what the
  # map never sees counts as free for the planner outside the exploration volume, so unseen walls
  # within the arm's reach would be traps; the floor under the arm is the mounting plane.
  - {name: floor, type: box, size_m: [4.20, 2.30, 0.02], position: [0.450, 0.0, -0.01]}
  - {name: wall_back, type: box, size_m: [0.04, 2.30, 1.86], position: [2.530, 0.0, 0.930]}
  # A ceiling beyond the arm's reach (1.62 m from the base): safe though unseen.
  - {name: ceiling, type: box, size_m: [2.70, 2.30, 0.02], position: [1.190, 0.0, 1.870]}

  # Triangle pointing at the robot: apex at x = 0.6, back edge at x = 1.1, 0.76 wide, 1.7 tall.
  - name: obstacle
    type: open_prism
    base_m: [[0.0, 0.0], [0.5, -0.38], [0.5, 0.38]]
    height_m: 1.7
    wall_thickness_m: 0.02
    position: [0.6, 0.0, 0.85]

  # Chair centred at (1.5, 0), seat 0.45 m high, backrest on the far side.
  - {name: chair_seat, type: box, size_m: [0.44, 0.44, 0.03], position: [1.5, 0.0, 0.45]}
  - {name: chair_leg_fl, type: cylinder, radius_m: 0.018, height_m: 0.435, position: [1.31, -0.19, 0.2175]}
  - {name: chair_leg_fr, type: cylinder, radius_m: 0.018, height_m: 0.435, position: [1.31, 0.19, 0.2175]}
  - {name: chair_leg_bl, type: cylinder, radius_m: 0.018, height_m: 0.435, position: [1.69, -0.19, 0.2175]}
  - {name: chair_leg_br, type: cylinder, radius_m: 0.018, height_m: 0.435, position: [1.69, 0.19, 0.2175]}
  - {name: chair_backrest, type: box, size_m: [0.03, 0.44, 0.42], position: [1.705, 0.0, 0.675]}

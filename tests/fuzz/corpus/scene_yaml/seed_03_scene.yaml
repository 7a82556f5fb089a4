# The fixture's ground truth: a 0.2 m cube on the floor (voxels 3..6 x 3..6 x 0..3).
name: fixture_box
exploration_volume: {min: [-0.25, -0.25, 0.0], max: [0.25, 0.25, 0.5]}
robot:
  file: robots/ur10e.yaml
  position: [0.0, -0.9, 0.0]
  start_joints: [0.0, -1.57, 1.57, -1.57, -1.57, 0.0]
primitives:
  - {name: cube, type: box, size_m: [0.2, 0.2, 0.2], position: [0.0, 0.0, 0.1]}

# A quick configuration for the end-to-end tests: fewer candidates and oracle poses.
seed: 7
sampling:
  n_candidates: 40
stop:
  max_iterations: 4
oracle:
  n_poses: 40

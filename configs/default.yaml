# Every parameter of `nbv explore`, with its default. Copy this file, change what you need, and
# pass it with --config; keys left out keep these defaults, unknown keys are errors. Each default
# is defined (and documented) once, at the config struct named in the section comment; a unit
# test checks that this file says exactly the same.

# Seed of every random draw of the run (sampling, planning, sensor noise); --seed overrides it.
seed: 1

# nbv::map::MapConfig (libs/map/include/nbv/map/occupancy_map.hpp), paper sec. 3.1.
map:
  backend: fast             # fast (our grid, dense or sparse; default) or octomap (octomap::OcTree reference)
  resolution_m: 0.04        # paper Table 1
  filter_scale: 2           # filter volume side / exploration volume side (paper Fig. 3)
  prob_hit: 0.7             # OctoMap's defaults from here on
  prob_miss: 0.4
  clamp_min: 0.1192
  clamp_max: 0.971
  occupancy_threshold: 0.5
  # max_range_m: 3.0        # rays longer than this are cut (free only); default: no limit
  absurd_range_m: 100       # points farther than this from the sensor are dropped as invalid
  threads: 0                # integration threads, 0 = all cores
  dense_budget_mb: 128      # flat filter-grid arrays up to this size (MiB), sparse 8^3 blocks beyond
  discretize: true          # beyond the paper: one ray per distinct endpoint voxel, to its centre (insertPointCloud's)
  far_points: carve         # beyond the paper: points outside the filter volume free their ray up to it (no endpoint); drop = paper Fig. 2

# nbv::sensor::CameraIntrinsics (libs/sensor/include/nbv/sensor/camera.hpp): give either
# hfov_deg/vfov_deg or fx/fy/cx/cy.
camera:
  width: 640
  height: 480
  hfov_deg: 58
  vfov_deg: 45
  min_range_m: 0.3          # also the near plane of Algorithm 1
  max_range_m: 3.5

# nbv::sensor::SensorConfig (libs/sensor/include/nbv/sensor/sensor_config.hpp): how frames become
# the clouds the map integrates.
sensor:
  # A pixel with no return (nothing there, or beyond max range): ignore, or clear_to_max_range
  # (free the voxels along its ray up to max_range_m). ignore, because on a real sensor black,
  # specular and too-near surfaces return nothing too, and clearing along those rays would erase
  # real obstacles; clear_to_max_range is for simulated or trusted sensors.
  no_return: ignore
  self_filter: true         # drop points on the arm's padded collision shapes (robot_self_filter)
  self_filter_padding_m: 0.04  # >= half a 40 mm voxel's diagonal

# nbv::views::SamplingConfig (libs/views/include/nbv/views/view_sampler.hpp), paper sec. 3.3.
sampling:
  n_candidates: 600         # N of Eq. 1; the paper's (Table 1's protocol) is 150, configs/paper.yaml (docs/EXPLORATION.md)
  quota: equal              # Eq. 1's N / N_clusters each; beyond the paper: size, sqrt_size, learnt_size, learnt_sqrt_size
  max_attempts_per_candidate: 40
  look_at: reach            # the centroid (paper 3.3) when the reach shell reaches the volume's top, else a frontier voxel (docs/ROBOT.md)
  front_hemisphere: true
  # front_direction_W: [1, 0, 0]   # default: from the shoulder towards the volume's centre
  shoulder_offset_B: [0, 0, 0]
  min_reach_m: 0.35
  # max_reach_m: 1.3        # default: the robot's reach radius
  min_height_m: 0.05
  # min_distance_to_target_m: 0.3  # default: the camera's min range
  ik_max_restarts: 5
  threads: 0

# nbv::evaluation::EvaluationConfig (libs/evaluation/include/nbv/evaluation/view_evaluator.hpp).
evaluation:
  type: voxel_sorting       # Algorithm 1; the others: docs/STRATEGIES.md (the registry's table)
  pixel_stride: 1           # per-pixel evaluators (per_pixel and the metrics)
  threads: 0

# nbv::scoring::ScoringConfig (libs/scoring/include/nbv/scoring/score.hpp), paper Eq. 2.
scoring:
  type: eq2                 # paper Eq. 2; the others: docs/STRATEGIES.md (the registry's table)
  w: 0.5                    # weight of posterior voxels (the authors' value)
  travel_cost_per_m: 0      # beyond the paper: rank by score x exp(-this x distance); 0 = off
  tour_size: 1              # beyond the paper: first view of a shortest tour over the best this many; 1 = the best
  tour_min_ratio: 0.5       #   a candidate joins the tour at utility >= this x the best's

# nbv::planning::PlannerConfig and CollisionConfig (libs/planning/include/nbv/planning/).
planning:
  time_limit_s: 3
  range_rad: 0              # RRT-Connect range, 0 = OMPL's default
  validity_resolution: 0.005
  interpolation_step_rad: 0.02
  simplify: true
  planner: rrt_connect      # reproducible; the others: docs/PLANNING.md (planning::planners())
  try_direct: true          # the straight joint segment when it is free
  shortcut_rounds_max: 20   # shortcutting rounds until converged; 0 = one simplifyMax
  shortcut_tolerance: 0.005 # converged when a round shortens the path by less than 0.5%
  shortcut_time_limit_s: 0  # optional wall-clock safety net, 0 = none (a cut-off path is not reproducible)
  camera_line: true         # beyond the paper: first try the camera's straight line to the view
  camera_line_step_m: 0.01  #   IK every 1 cm and every camera_line_step_rad of rotation
  camera_line_step_rad: 0.03
  camera_line_max_joint_step_rad: 0.3  # a larger joint change between two poses is a branch jump
  camera_line_around_base: true  # else the curve around the base axis (radius, azimuth, height linear)
  padding_m: 0.02
  unknown_is_obstacle: true # unknown voxels of the exploration volume are obstacles
  backend: fast             # the engine's own check (FCL is the tests' reference only)
  self_padding_m: 0
  mounting_plane: true      # no link below the plane the robot stands on

# nbv::exploration::StopConfig (libs/exploration/include/nbv/exploration/config.hpp), sec. 3.6.
stop:
  score_threshold: 0.001    # 0.1%, the paper's
  max_iterations: 30
  max_plan_attempts: 8      # candidates tried in score order when planning fails (Fig. 1)
  stall_iterations: 3       # beyond the paper: stop when the last 3 iterations together
  stall_fraction: 0.001     #   revealed less than 0.1% of the volume (0 disables)
  visit_final_view: false   # paper 3.6 visits the below-threshold view before stopping (true)
  calibrated_views: 0       # threshold on best score x precision of the last this many views; 0 = on the score (paper)

# nbv::exploration::SensingConfig: frames taken while the arm moves (paper sec. 4.1).
sensing:
  step_distance_m: 0.1
  step_angle_deg: 10
  sense_while_moving: true

# nbv::scoring::VisibilityLearningConfig (libs/scoring/include/nbv/scoring/visibility.hpp), beyond
# the paper: a voxel a visited view expected and did not reveal weighs miss_discount per such miss
# for later views whose direction to it is within miss_cone_deg of the missed one.
learning:
  enabled: true
  miss_discount: 0.25
  miss_cone_deg: 30
  no_return: true           # a no-return pixel's ray misses every unknown voxel it crossed, from its direction
  no_return_cone_deg: 10    #   and discounts views within this cone of that direction

# nbv::sensor_sim::DepthNoise (simulator only): sigma(z) = a + b (z - c)^2, Nguyen et al. 2012.
noise:
  enabled: true
  a_m: 0.0012
  b_per_m: 0.0019
  c_m: 0.4

# nbv::simulation::OracleConfig (simulator only): the coverage judge beside the loop.
oracle:
  enabled: true
  n_poses: 400
  max_attempts: 20000
  min_reach_m: 0.3
  front_hemisphere: true
  seed: 12345

# Paper mode: the algorithm of Santos et al. 2020 (section 3, Algorithm 1, Eq. 2) as closely as
# this simulated world allows, with Table 1's protocol (40 mm, 150 candidates, 0.1%). Keys left
# out keep the defaults of configs/default.yaml; what is set here is every place where the default
# departs from the paper's algorithm. docs/RESULTS.md measures each departure on its own.
#
# Kept from the default although the paper does not say it, because the world needs it or it is
# the motion layer rather than the algorithm (docs/RESULTS.md, "Paper mode"):
#  - candidates are valid goals only, and the stop rule uses the best valid score (the authors'
#    implementation stops on the pose it planned to and executed);
#  - IK returns the solution nearest to the current joints; paths are shortened;
#  - the planner knows the plane the robot stands on; the no_progress safety stop.

# Paper 3.6: the below-threshold pose "is still visited since it was evaluated but will be the last".
stop:
  visit_final_view: true
  calibrated_views: 0       # the threshold on the predicted score itself (Eq. 2)

# Eq. 2 only: no travel cost in the ranking, the single best view first (no tour).
scoring:
  travel_cost_per_m: 0
  tour_size: 1

# Table 1's 150 candidates per iteration (Eq. 1's N), shared equally among the clusters (Eq. 1).
sampling:
  n_candidates: 150
  quota: equal
  look_at: centroid         # paper 3.3, whatever the arm's reach

# One ray per point into the OctoMap, as insertPointCloud does by default (the default casts one
# ray per distinct endpoint voxel: map.discretize).
map:
  discretize: false
  far_points: drop          # paper Fig. 2: a point outside the filter volume is dropped with its ray

# No learning of what cannot be seen: every unknown voxel counts as Eq. 2 says.
learning:
  enabled: false

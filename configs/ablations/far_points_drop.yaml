# Default, but points outside the filter volume are dropped with their ray (map.far_points: drop,
# the paper's Fig. 2) instead of freeing it up to the filter volume's boundary.
map:
  far_points: drop

# Default plus the travel cost: candidates ranked by score x exp(-0.5 x distance in m) (nbvplanner's gain x exp(-lambda d)).
scoring:
  travel_cost_per_m: 0.5

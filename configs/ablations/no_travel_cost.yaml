# Default without the travel cost: candidates ranked by score alone, as in the paper (scoring.travel_cost_per_m 0).
scoring:
  travel_cost_per_m: 0

# Default with the paper's 150 candidates per iteration (Eq. 1's N) instead of 600.
sampling:
  n_candidates: 150

# Default with the paper's 150 candidates per iteration (Eq. 1's N, Table 1's protocol) instead of 600.
sampling:
  n_candidates: 150

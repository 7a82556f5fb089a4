# Default with 600 candidates per iteration (Eq. 1's N) instead of the paper's 150 (issue 22: measured, not the default).
sampling:
  n_candidates: 600

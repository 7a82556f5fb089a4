# Default with 600 candidates and the calibrated stop together (issue 22's best measured combination).
sampling:
  n_candidates: 600
stop:
  calibrated_views: 2

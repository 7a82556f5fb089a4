# Default with the uncalibrated stop: the threshold on the predicted best score (Eq. 2 as the paper).
stop:
  calibrated_views: 0

# Default with the calibrated stop: the threshold on best score x the precision of the last 2 visited views (issue 22).
stop:
  calibrated_views: 2

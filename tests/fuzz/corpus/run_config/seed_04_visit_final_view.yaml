# Default, but the below-threshold view is still visited before stopping (the paper's rule, sec. 3.6).
stop:
  visit_final_view: true

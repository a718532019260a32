name: limits
description: Surface limits +-1.5 deg per elevon (dD within +-3 deg) and a dD rate limit of 10 deg/s (5 deg/s per surface).
steps: 300
reference: step:10
seed: 5
controller:
  elevon_limit_deg: 1.5
plant:
  rate_limit_deg_s: 10.0
spec:
  settling_time_s: 10.0      # into the settling_band_pct band of the 10 deg step
  overshoot_pct: 20.0
  steady_error_deg: 0.2      # |mean roll error| over the last 10 % of the run
  max_abs_roll_deg: 90.0
  settling_band_pct: 2.0

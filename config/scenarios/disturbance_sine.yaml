name: disturbance_sine
description: Sinusoidal matched disturbance on dD, 0.5 deg amplitude, 10 s period.
steps: 300
reference: step:10
seed: 3
plant:
  disturbance_sine_deg: 0.5
  disturbance_period_s: 10.0
spec:
  settling_time_s: 10.0      # into the settling_band_pct band of the 10 deg step
  overshoot_pct: 20.0
  steady_error_deg: 0.2      # |mean roll error| over the last 10 % of the run
  max_abs_roll_deg: 90.0
  settling_band_pct: 2.0

name: delay
description: One extra sample (0.2 s) of transport delay between the mixer and the plant, unknown to the controller.
steps: 300
reference: step:10
seed: 6
plant:
  delay_steps: 1
spec:
  settling_time_s: 10.0      # into the settling_band_pct band of the 10 deg step
  overshoot_pct: 20.0
  steady_error_deg: 0.2      # |mean roll error| over the last 10 % of the run
  max_abs_roll_deg: 90.0
  settling_band_pct: 2.0

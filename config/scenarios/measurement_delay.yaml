name: measurement_delay
description: >-
  One sample (0.2 s) of measurement delay with +-0.05 s uniform jitter (outputs
  interpolated between samples), unknown to the controller; elevon effectiveness
  x U[0.7, 1.3], 0.5 deg matched disturbance, 0.2 deg noise.
steps: 300
reference: step:10
seed: 8
controller:
  elevon_limit_deg: 20.0
plant:
  gain_scale: {uniform: [0.7, 1.3]}
  disturbance_deg: 0.5
  noise_deg: 0.2
  measurement_delay_s: 0.2
  measurement_jitter_s: 0.05
spec:
  settling_time_s: 10.0
  overshoot_pct: 20.0
  steady_error_deg: 0.2
  max_abs_roll_deg: 90.0
  settling_band_pct: 5.0

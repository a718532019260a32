name: actuator
description: >-
  Servo nonlinearities: dD rate limit 30 deg/s (15 deg/s per surface) and a 0.2 deg dead
  band, elevon effectiveness x U[0.7, 1.3], 0.5 deg matched disturbance, 0.2 deg noise.
steps: 300
reference: step:10
seed: 7
controller:
  elevon_limit_deg: 20.0
plant:
  gain_scale: {uniform: [0.7, 1.3]}
  disturbance_deg: 0.5
  noise_deg: 0.2
  rate_limit_deg_s: 30.0
  dead_band_deg: 0.2
spec:
  settling_time_s: 10.0
  overshoot_pct: 20.0
  steady_error_deg: 0.2
  max_abs_roll_deg: 90.0
  settling_band_pct: 5.0

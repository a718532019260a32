name: everything
description: >-
  Everything at once: the robust set's mismatch (gain x U[0.5, 1.5], poles x U[0.7, 1.3]),
  0.5 deg constant disturbance and 0.2 deg noise, plus light Dryden turbulence on both
  channels, dD rate limit 30 deg/s with a 0.2 deg dead band, and 0.2 +- 0.05 s of
  measurement delay.
steps: 300
reference: step:10
seed: 9
controller:
  elevon_limit_deg: 20.0
plant:
  gain_scale: {uniform: [0.5, 1.5]}
  pole_scale: {uniform: [0.7, 1.3]}
  disturbance_deg: 0.5
  noise_deg: 0.2
  turbulence: light
  turbulence_channel: both
  rate_limit_deg_s: 30.0
  dead_band_deg: 0.2
  measurement_delay_s: 0.2
  measurement_jitter_s: 0.05
spec:
  settling_time_s: 10.0
  overshoot_pct: 20.0
  steady_error_deg: 1.0      # the gust moves the roll: |mean error| over the last 6 s
  max_abs_roll_deg: 90.0
  settling_band_pct: 25.0    # 2.5 deg band: the gusts move the roll by degrees

name: turbulence_unmatched_light
description: >-
  Dryden roll-rate gust (MIL-F-8785C light) through the roll subsidence as an unmatched
  roll-angle perturbation (about 1 deg standard deviation), elevon effectiveness
  x U[0.7, 1.3], 0.2 deg output noise, +-20 deg surfaces.
steps: 300
reference: step:10
seed: 8787
controller:
  elevon_limit_deg: 20.0
plant:
  gain_scale: {uniform: [0.7, 1.3]}
  noise_deg: 0.2
  turbulence: light
  turbulence_channel: unmatched
spec:
  settling_time_s: 10.0
  overshoot_pct: 20.0
  steady_error_deg: 1.0      # the gust moves the roll: |mean error| over the last 6 s
  max_abs_roll_deg: 90.0
  settling_band_pct: 25.0    # 2.5 deg band: the gusts move the roll by degrees

name: robust
description: >-
  Headline robustness set: elevon effectiveness x U[0.5, 1.5], continuous-equivalent
  poles x U[0.7, 1.3] (z -> exp(s T) of the scaled s = ln(z)/T), 0.5 deg constant matched
  disturbance on dD, 0.2 deg output noise on phi and psi, +-20 deg surface limits.
steps: 300
reference: step:10
seed: 15035
controller:
  elevon_limit_deg: 20.0
plant:
  gain_scale: {uniform: [0.5, 1.5]}
  pole_scale: {uniform: [0.7, 1.3]}
  disturbance_deg: 0.5
  noise_deg: 0.2
spec:
  settling_time_s: 10.0      # into the settling_band_pct band of the 10 deg step
  overshoot_pct: 20.0
  steady_error_deg: 0.2      # |mean roll error| over the last 10 % of the run
  max_abs_roll_deg: 90.0
  settling_band_pct: 5.0      # success band: 0.5 deg, 2.5 x the 0.2 deg output noise

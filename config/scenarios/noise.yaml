name: noise
description: White output noise on phi and psi, 0.2 deg standard deviation, a new seed per run.
steps: 300
reference: step:10
seed: 4
plant:
  noise_deg: 0.2
spec:
  settling_time_s: 10.0      # into the settling_band_pct band of the 10 deg step
  overshoot_pct: 20.0
  steady_error_deg: 0.2      # |mean roll error| over the last 10 % of the run
  max_abs_roll_deg: 90.0
  settling_band_pct: 5.0      # success band: 0.5 deg, 2.5 x the 0.2 deg output noise

# The conditions the X8 flies in JSBSim (p15035 fly), on its identified 5 Hz model, for
# tuning every law by the same procedure (p15035 tune --battery this file);
# bench/rate_table.py carries it to N Hz (p15035_autopilot/study/at_rate.py: the N Hz
# model, the same seconds). Unlike battery_x8.yaml (the paper's noisy-measurement
# families: 0.2 deg noise in every family, 0.2 s delay), the noise is the attitude
# resolution of `p15035 fly` (0.03 deg: JSBSim's attitudes are exact) and the
# disturbances are what a flying wing meets: turbulence, gusts, trim offsets and steps.
# Family i draws from seed * 100 + i (seed: this file's or --seed).
name: flight_x8
description: >-
  Flight conditions of the JSBSim X8 on its identified 5 Hz model with moderate
  uncertainty (gain x U[0.7, 1.3], poles x U[0.85, 1.15]) and 0.03 deg noise: light and
  moderate turbulence, 1-cos gusts, constant and step roll moments, slow sines.
seed: 15035
settle_s: 10.0
bands_deg: [0.5, 1.0]
base:
  steps: 300
  reference: step:10
  controller:
    elevon_limit_deg: 25.0       # the X8's actuator clip
    model: data/aircraft/x8/identified_model.yaml
  plant:
    model: data/aircraft/x8/identified_model.yaml
    gain_scale: {uniform: [0.7, 1.3]}
    pole_scale: {uniform: [0.85, 1.15]}
    noise_deg: 0.03
  spec:
    settling_time_s: 10.0
    settling_band_pct: 5.0
families:
  # --- training ---------------------------------------------------------------------------
  - name: turbulence_light_matched
    split: training
    plant: {turbulence: light, turbulence_channel: matched}
  - name: turbulence_moderate
    split: training
    plant: {turbulence: moderate, turbulence_channel: both}
  - name: gust
    split: training
    plant:
      disturbances:
        - {kind: gust, time_s: {uniform: [15, 45]}, duration_s: {uniform: [2, 8]},
           size_deg: {signed_uniform: [0.5, 1.5]}}
  - name: constant_pos
    split: training
    plant:
      disturbances: [{kind: constant, size_deg: {uniform: [0.2, 0.8]}}]
  - name: step
    split: training
    plant:
      disturbances:
        - {kind: step, time_s: {uniform: [15, 45]}, size_deg: {signed_uniform: [0.3, 0.8]}}
  # --- held out ---------------------------------------------------------------------------
  - name: turbulence_light_unmatched
    split: held-out
    plant: {turbulence: light, turbulence_channel: unmatched}
  - name: constant_neg
    split: held-out
    plant:
      disturbances: [{kind: constant, size_deg: {uniform: [-0.8, -0.2]}}]
  - name: slow_sine
    split: held-out
    plant:
      disturbances:
        - {kind: sine, size_deg: {uniform: [0.2, 0.6]}, period_s: {uniform: [20, 120]},
           phase_deg: {uniform: [0, 360]}}

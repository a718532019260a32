# The battery of battery.yaml on the nominal X8's identified model (design and plant model:
# data/aircraft/x8/identified_model.yaml), for the sets the flights fly (config/tuned/battery/x8).
# Families, draws and split as in battery.yaml.
# Battery of condition families for p15035 study/tune --battery (p15035_autopilot.study.battery).
# Every family is a scenario: `base` merged with the family's own keys (plant keys merged
# one level deep). Success at a band b: bounded and |phi - r| <= b from settle_s to the end.
# split: training families are what `p15035 tune --battery` sees; held-out families are
# only evaluated. Family i draws from seed * 100 + i (seed: this file's or --seed).
name: battery_x8
description: >-
  Families of conditions for one law: constant, step, ramp, slow and fast sine and
  1-cos gust disturbances, light and moderate Dryden turbulence, noise, measurement delay
  with jitter, wide model uncertainty, loss of effectiveness and a stuck elevon, each
  on the identified X8 model with moderate uncertainty (gain x U[0.7, 1.3], poles x U[0.85, 1.15]) and 0.2 deg noise.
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
    noise_deg: 0.2
  spec:
    settling_time_s: 10.0
    settling_band_pct: 5.0
families:
  # --- training ---------------------------------------------------------------------------
  - name: constant_pos
    split: training
    plant:
      disturbances: [{kind: constant, size_deg: {uniform: [0.2, 0.8]}}]
  - name: step
    split: training
    plant:
      disturbances:
        - {kind: step, time_s: {uniform: [15, 45]}, size_deg: {signed_uniform: [0.3, 0.8]}}
  - name: slow_sine
    split: training
    plant:
      disturbances:
        - {kind: sine, size_deg: {uniform: [0.2, 0.6]}, period_s: {uniform: [20, 120]},
           phase_deg: {uniform: [0, 360]}}
  - name: gust
    split: training
    plant:
      disturbances:
        - {kind: gust, time_s: {uniform: [15, 45]}, duration_s: {uniform: [2, 8]},
           size_deg: {signed_uniform: [0.5, 1.5]}}
  - name: turbulence_light_matched
    split: training
    plant: {turbulence: light, turbulence_channel: matched}
  - name: noise
    split: training
    plant: {noise_deg: {uniform: [0.1, 0.4]}}
  - name: delay_jitter
    split: training
    plant: {measurement_delay_s: 0.2, measurement_jitter_s: 0.05}
  - name: loss_of_effectiveness
    split: training
    plant:
      fault: {kind: loss, surface: either, loss: {uniform: [0.3, 0.7]},
              time_s: {uniform: [15, 45]}}
  # --- held out ---------------------------------------------------------------------------
  - name: constant_neg
    split: held-out
    plant:
      disturbances: [{kind: constant, size_deg: {uniform: [-0.8, -0.2]}}]
  - name: ramp
    split: held-out
    plant:
      disturbances:
        - {kind: ramp, time_s: {uniform: [10, 30]}, duration_s: {uniform: [5, 20]},
           size_deg: {signed_uniform: [0.3, 0.8]}}
  - name: fast_sine
    split: held-out
    plant:
      disturbances:
        - {kind: sine, size_deg: {uniform: [0.1, 0.3]}, period_s: {uniform: [5, 15]},
           phase_deg: {uniform: [0, 360]}}
  - name: turbulence_light_unmatched
    split: held-out
    plant: {turbulence: light, turbulence_channel: unmatched}
  - name: turbulence_moderate
    split: held-out
    plant: {turbulence: moderate, turbulence_channel: both}
  - name: wide_uncertainty
    split: held-out
    plant:
      gain_scale: {uniform: [0.5, 1.5]}
      pole_scale: {uniform: [0.7, 1.3]}
      disturbance_deg: 0.5
  - name: stuck_elevon
    split: held-out
    plant:
      fault: {kind: stuck, surface: either, angle_deg: {uniform: [-3, 3]},
              time_s: {uniform: [15, 45]}}
  - name: step_and_sine
    split: held-out
    plant:
      disturbances:
        - {kind: step, time_s: {uniform: [15, 45]}, size_deg: {signed_uniform: [0.2, 0.5]}}
        - {kind: sine, size_deg: {uniform: [0.1, 0.3]}, period_s: {uniform: [20, 60]}}

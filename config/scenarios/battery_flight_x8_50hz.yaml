# battery_flight_x8.yaml carried to 50 Hz by p15035_autopilot.study.at_rate (generated:
# the same conditions in seconds, the model data/aircraft/x8/identified_model_50hz.yaml,
# steps x 10). The battery config/tuned/battery/x8_50hz is tuned on (p15035 tune --battery
# this file --laws pid,dsmc-kf --budget 60 --train-runs 24); test/test_at_rate.py keeps
# it equal to what at_rate gives, the description aside.
name: flight_x8_50hz
description: 'Flight conditions of the JSBSim X8 on its identified 50 Hz model with
  moderate uncertainty (gain x U[0.7, 1.3], poles x U[0.85, 1.15]) and 0.03 deg noise:
  light and moderate turbulence, 1-cos gusts, constant and step roll moments, slow
  sines.'
seed: 15035
settle_s: 10.0
bands_deg:
- 0.5
- 1.0
base:
  steps: 3000
  reference: step:10
  controller:
    elevon_limit_deg: 25.0
    model: data/aircraft/x8/identified_model_50hz.yaml
  plant:
    model: data/aircraft/x8/identified_model_50hz.yaml
    gain_scale:
      uniform:
      - 0.7
      - 1.3
    pole_scale:
      uniform:
      - 0.85
      - 1.15
    noise_deg: 0.03
  spec:
    settling_time_s: 10.0
    settling_band_pct: 5.0
families:
- name: turbulence_light_matched
  split: training
  plant:
    turbulence: light
    turbulence_channel: matched
- name: turbulence_moderate
  split: training
  plant:
    turbulence: moderate
    turbulence_channel: both
- name: gust
  split: training
  plant:
    disturbances:
    - kind: gust
      time_s:
        uniform:
        - 15
        - 45
      duration_s:
        uniform:
        - 2
        - 8
      size_deg:
        signed_uniform:
        - 0.5
        - 1.5
- name: constant_pos
  split: training
  plant:
    disturbances:
    - kind: constant
      size_deg:
        uniform:
        - 0.2
        - 0.8
- name: step
  split: training
  plant:
    disturbances:
    - kind: step
      time_s:
        uniform:
        - 15
        - 45
      size_deg:
        signed_uniform:
        - 0.3
        - 0.8
- name: turbulence_light_unmatched
  split: held-out
  plant:
    turbulence: light
    turbulence_channel: unmatched
- name: constant_neg
  split: held-out
  plant:
    disturbances:
    - kind: constant
      size_deg:
        uniform:
        - -0.8
        - -0.2
- name: slow_sine
  split: held-out
  plant:
    disturbances:
    - kind: sine
      size_deg:
        uniform:
        - 0.2
        - 0.6
      period_s:
        uniform:
        - 20
        - 120
      phase_deg:
        uniform:
        - 0
        - 360

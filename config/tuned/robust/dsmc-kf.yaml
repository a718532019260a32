# Tuned by p15035 tune --scenario config/scenarios/robust.yaml --budget 600 (differential evolution, 560 evaluations)
# on 300 training runs, seed 15035. Objective J = 100 (1 - success) + P95 RMS error [deg] + 10 max(0, P95 TV dD / 60 - 1) + 10 max(0, P95 max|dD| / 20 - 1)
# Training: J 4.58, success 97.3%, P95 RMS 1.391 deg, P95 TV 63.13 deg, P95 max|dD| 4.209 deg.
# Load: p15035 simulate/montecarlo --params FILE; controller node: --ros-args --params-file FILE.
controller:
  ros__parameters:
    law: dsmc-kf
    q_per_s: 4.090130609384412
    eps: 2.1238957768759685
    sliding_poles:
    - 0.8940668291751157
    - 0.7562328363869595
    - 0.7562328363869595
    boundary_layer: 1.7860661486437144
    disturbance_var_deg2: 0.035563415315000034
    process_var_deg2: 0.15196617219228697

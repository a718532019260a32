# Tuned by p15035 tune --scenario config/scenarios/robust.yaml --budget 600 (differential evolution, 576 evaluations)
# on 300 training runs, seed 15035. Objective J = 100 (1 - success) + P95 RMS error [deg] + 10 max(0, P95 TV dD / 60 - 1) + 10 max(0, P95 max|dD| / 20 - 1)
# Training: J 1.21, success 100.0%, P95 RMS 1.21 deg, P95 TV 43.29 deg, P95 max|dD| 7.542 deg.
# Load: p15035 simulate/montecarlo --params FILE; controller node: --ros-args --params-file FILE.
controller:
  ros__parameters:
    law: dsmc-hold
    q_per_s: 0.41398317322416855
    eps: 1.4461281884366755
    sliding_poles:
    - 0.6881380614499191
    - 0.32458138785582547
    - 0.32458138785582547
    boundary_layer: 1.9712135204994623
    disturbance_var_deg2: 0.010476488304550202
    process_var_deg2: 0.7654683842242362
    hold_filter_pole: 0.6183278425515984
    hold_gain: 0.27101695658191444

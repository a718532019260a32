# Tuned by p15035 tune --scenario config/scenarios/robust.yaml --budget 200 (differential evolution, 189 evaluations)
# on 300 training runs, seed 15035. Objective J = 100 (1 - success) + P95 RMS error [deg] + 10 max(0, P95 TV dD / 60 - 1) + 10 max(0, P95 max|dD| / 20 - 1)
# Training: J 4.489, success 97.0%, P95 RMS 1.489 deg, P95 TV 40.21 deg, P95 max|dD| 3.776 deg.
# Load: p15035 simulate/montecarlo --params FILE; controller node: --ros-args --params-file FILE.
controller:
  ros__parameters:
    law: dsmc-kf
    q_per_s: 0.9134275047184695
    eps: 1.2529669591459498
    sliding_poles:
    - 0.9294190930272566
    - 0.32715276100404433
    - 0.32715276100404433
    boundary_layer: 1.0694986245085958
    disturbance_var_deg2: 0.0014350246910701883
    process_var_deg2: 0.015791769712861958

# Tuned by p15035 tune --battery config/scenarios/battery.yaml --budget 120 (differential evolution, 112 evaluations)
# on 32 runs of each training family, seed 15035. Objective J = mean over training families of 100 (1 - success) + 20 P95 RMS after settling [deg] + 10 max(0, P95 TV / 60 deg - 1) + 10 max(0, P95 max|dD| / 20 deg - 1), equal weights.
# Training: J 43.39, mean success 63.3%; validation (seed 777): J 42.35, mean success 64.1%.
# Load: p15035 study --battery FILE --params DIR; controller node: --ros-args --params-file FILE.
controller:
  ros__parameters:
    law: dsmc-kf
    q_per_s: 4.21431057976423
    eps: 1.467192289776465
    sliding_poles:
    - 0.7957599843966563
    - 0.8426724308510288
    - 0.8426724308510288
    boundary_layer: 0.7709338891322606
    disturbance_var_deg2: 0.029369009099268338
    process_var_deg2: 0.009030627722632077

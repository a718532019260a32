# Tuned by p15035 tune --battery config/scenarios/battery.yaml --budget 120 (differential evolution, 108 evaluations)
# on 32 runs of each training family, seed 15035. Objective J = mean over training families of 100 (1 - success) + 20 P95 RMS after settling [deg] + 10 max(0, P95 TV / 60 deg - 1) + 10 max(0, P95 max|dD| / 20 deg - 1), equal weights.
# Training: J 43.04, mean success 63.3%; validation (seed 777): J 42.06, mean success 64.1%.
# Load: p15035 study --battery FILE --params DIR; controller node: --ros-args --params-file FILE.
controller:
  ros__parameters:
    law: dsmc-hold
    q_per_s: 0.3002532108934841
    eps: 1.4760383478940433
    sliding_poles:
    - 0.24209230488823852
    - 0.4921821185262388
    - 0.4921821185262388
    boundary_layer: 2.7517978494194
    disturbance_var_deg2: 0.00391362919936702
    process_var_deg2: 0.14277004552435948
    hold_filter_pole: 0.08475472695499353
    hold_gain: 0.44832036270261866

# Tuned by p15035 tune --battery config/scenarios/battery.yaml --budget 240 (differential evolution, 240 evaluations)
# on 128 runs of each training family, seed 15035. Objective J = mean_f l_f + T ln sum_f exp(l_f / T), T = 1, over the training families, with l_f = 100 (s*_f - s_f) / 3 (if s*_f >= 50%) + 100 ln(P95 RMS_f / RMS*_f) / 15 + (10 max(0, P95 TV / 60 deg - 1) + 10 max(0, P95 max|dD| / 20 deg - 1)) / 3; s*_f, RMS*_f: the best success and P95 RMS of every law starting set on the same draws.
# Training: J 5.339, mean success 62.3%; validation (seed 777): J 5.113, mean success 62.1%.
# Load: p15035 study --battery FILE --params DIR; controller node: --ros-args --params-file FILE.
controller:
  ros__parameters:
    law: dsmc-kf
    sliding_poles:
    - 0.24084342889577826
    - 0.8641405977119371
    - 0.8641405977119371
    q_per_s: 2.433539987567929
    eps: 1.7879648771978123
    boundary_layer: 1.952620132291858
    process_var_deg2: 0.03045208115110754
    disturbance_var_deg2: 0.0033235435427121044
    disturbance_rate_var_deg2: 0.000000011031050736145049

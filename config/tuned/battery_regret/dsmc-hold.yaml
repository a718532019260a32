# Tuned by p15035 tune --battery config/scenarios/battery.yaml --budget 240 (differential evolution, 240 evaluations)
# on 128 runs of each training family, seed 15035. Objective J = mean_f l_f + T ln sum_f exp(l_f / T), T = 1, over the training families, with l_f = 100 (s*_f - s_f) / 3 (if s*_f >= 50%) + 100 ln(P95 RMS_f / RMS*_f) / 15 + (10 max(0, P95 TV / 60 deg - 1) + 10 max(0, P95 max|dD| / 20 deg - 1)) / 3; s*_f, RMS*_f: the best success and P95 RMS of every law starting set on the same draws.
# Training: J 5.427, mean success 63.2%; validation (seed 777): J 4.827, mean success 62.3%.
# Load: p15035 study --battery FILE --params DIR; controller node: --ros-args --params-file FILE.
controller:
  ros__parameters:
    law: dsmc-hold
    sliding_poles:
    - 0.24209230488823852
    - 0.49218211852623883
    - 0.49218211852623883
    q_per_s: 0.3002532108934841
    eps: 1.476038347894043
    boundary_layer: 2.7517978494193995
    hold_filter_pole: 0.08475472695499353
    hold_gain: 0.44832036270261866
    process_var_deg2: 0.14277004552435948
    disturbance_var_deg2: 0.00391362919936702
    disturbance_rate_var_deg2: 0.00000001

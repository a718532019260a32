# Tuned by p15035 tune --battery config/scenarios/battery.yaml --budget 240 (differential evolution, 216 evaluations)
# on 128 runs of each training family, seed 15035. Objective J = mean_f l_f + T ln sum_f exp(l_f / T), T = 1, over the training families, with l_f = 100 (s*_f - s_f) / 3 (if s*_f >= 50%) + 100 ln(P95 RMS_f / RMS*_f) / 15 + (10 max(0, P95 TV / 60 deg - 1) + 10 max(0, P95 max|dD| / 20 deg - 1)) / 3; s*_f, RMS*_f: the best success and P95 RMS of every law starting set on the same draws.
# Training: J 5.488, mean success 63.5%; validation (seed 777): J 5.76, mean success 62.7%.
# Load: p15035 study --battery FILE --params DIR; controller node: --ros-args --params-file FILE.
controller:
  ros__parameters:
    law: dsmc-sta
    sliding_poles:
    - 0.9165446723518436
    - 0.4767440039400218
    - 0.4767440039400218
    q_per_s: 3.7398086862466764
    boundary_layer: 2.435910553859435
    sta_k1: 2.442525359336365
    sta_k2: 0.05568861171935752
    process_var_deg2: 0.002581185114706948
    disturbance_var_deg2: 0.0010728745143945618
    disturbance_rate_var_deg2: 0.00000006443460208983866

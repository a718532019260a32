# Tuned by p15035 tune --battery config/scenarios/battery.yaml --budget 240 (differential evolution, 240 evaluations)
# on 128 runs of each training family, seed 15035. Objective J = mean_f l_f + T ln sum_f exp(l_f / T), T = 1, over the training families, with l_f = 100 (s*_f - s_f) / 3 (if s*_f >= 50%) + 100 ln(P95 RMS_f / RMS*_f) / 15 + (10 max(0, P95 TV / 60 deg - 1) + 10 max(0, P95 max|dD| / 20 deg - 1)) / 3; s*_f, RMS*_f: the best success and P95 RMS of every law starting set on the same draws.
# Training: J 4.732, mean success 62.6%; validation (seed 777): J 4.793, mean success 61.8%.
# Load: p15035 study --battery FILE --params DIR; controller node: --ros-args --params-file FILE.
controller:
  ros__parameters:
    law: mrsmc-kf
    sliding_poles:
    - 0.8740039106792463
    - 0.5243513037283682
    - 0.5243513037283682
    reference_poles:
    - 0.9044
    - 0.8512046981305127
    - 0.8512046981305127
    - 0.8512046981305127
    phi_r: 0.11973158466558348
    reaching_boost: 0.4487563003727413
    reaching_width: 1.353328975084894
    compensation_pole: 0.9674183884240061
    process_var_deg2: 0.003853564669910552
    disturbance_var_deg2: 0.0008980605855999024
    disturbance_rate_var_deg2: 0.000004506046553477121

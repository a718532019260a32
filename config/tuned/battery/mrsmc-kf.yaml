# Tuned by p15035 tune --battery battery --budget 240 (differential evolution, 240 evaluations)
# on 64 runs of each training family, seed 15035. Objective J = mean_f l_f + T ln sum_f exp(l_f / T), T = 1, over the training families, with l_f = 100 (s*_f - s_f) / 3 (if s*_f >= 50%) + 100 ln(P95 RMS_f / RMS*_f) / 15 + (10 max(0, P95 TV / 60 deg - 1) + 10 max(0, P95 max|dD| / 20 deg - 1)) / 3; s*_f, RMS*_f: the best success and P95 RMS of every law starting set on the same draws.
# Training: J 6.14, mean success 65.4%; validation (seed 777): J 7.681, mean success 63.9%.
# Load: p15035 study --battery FILE --params DIR; controller node: --ros-args --params-file FILE.
controller:
  ros__parameters:
    law: mrsmc-kf
    sliding_poles:
    - 0.27900058858590027
    - 0.8517537520808776
    - 0.8517537520808776
    reference_poles:
    - 0.9044
    - 0.6095772764384485
    - 0.6095772764384485
    - 0.6095772764384485
    phi_r: 0.276903540713218
    reaching_boost: 0.418583378336901
    reaching_width: 1.6536433308905965
    compensation_pole: 0.8469950839163306
    process_var_deg2: 0.00947905357023483
    disturbance_var_deg2: 0.09277651756279959
    disturbance_rate_var_deg2: 0.000007782836257136263

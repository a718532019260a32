# Tuned by p15035 tune --battery config/scenarios/battery.yaml --budget 240 (differential evolution, 240 evaluations)
# on 128 runs of each training family, seed 15035. Objective J = mean_f l_f + T ln sum_f exp(l_f / T), T = 1, over the training families, with l_f = 100 (s*_f - s_f) / 3 (if s*_f >= 50%) + 100 ln(P95 RMS_f / RMS*_f) / 15 + (10 max(0, P95 TV / 60 deg - 1) + 10 max(0, P95 max|dD| / 20 deg - 1)) / 3; s*_f, RMS*_f: the best success and P95 RMS of every law starting set on the same draws.
# Training: J 5.03, mean success 63.1%; validation (seed 777): J 5.453, mean success 62.5%.
# Load: p15035 study --battery FILE --params DIR; controller node: --ros-args --params-file FILE.
controller:
  ros__parameters:
    law: lqr
    lqr_q_roll: 2.6359122799371653
    lqr_q_int: 0.5344324361867107
    lqr_q_state: 0.00000582501235558388

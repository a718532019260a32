# Tuned by p15035 tune --battery config/scenarios/battery.yaml --budget 120 (differential evolution, 120 evaluations)
# on 32 runs of each training family, seed 15035. Objective J = mean over training families of 100 (1 - success) + 20 P95 RMS after settling [deg] + 10 max(0, P95 TV / 60 deg - 1) + 10 max(0, P95 max|dD| / 20 deg - 1), equal weights.
# Training: J 44.11, mean success 62.5%; validation (seed 777): J 43.7, mean success 62.9%.
# Load: p15035 study --battery FILE --params DIR; controller node: --ros-args --params-file FILE.
controller:
  ros__parameters:
    law: lqr
    lqr_q_roll: 1.9603245983564759
    lqr_q_int: 0.3635092567475935
    lqr_q_state: 2.3370326748735374e-06

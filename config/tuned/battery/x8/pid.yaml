# Tuned by p15035 tune --battery config/scenarios/battery_x8.yaml --budget 80 (differential evolution, 80 evaluations)
# on 24 runs of each training family, seed 15035. Objective J = mean over training families of 100 (1 - success) + 20 P95 RMS after settling [deg] + 10 max(0, P95 TV / 60 deg - 1) + 10 max(0, P95 max|dD| / 20 deg - 1), equal weights.
# Training: J 44.77, mean success 61.5%; validation (seed 777): J 45.56, mean success 60.9%.
# Load: p15035 study --battery FILE --params DIR; controller node: --ros-args --params-file FILE.
controller:
  ros__parameters:
    law: pid
    pid_time_constant_s: 0.641066101154713
    pid_kp_s: 0.22638971372578304
    pid_ki: 0.9066902823021553
    pid_ff_s: 0.1360129875635684

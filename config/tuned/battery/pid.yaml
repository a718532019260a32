# Tuned by p15035 tune --battery config/scenarios/battery.yaml --budget 120 (differential evolution, 120 evaluations)
# on 32 runs of each training family, seed 15035. Objective J = mean over training families of 100 (1 - success) + 20 P95 RMS after settling [deg] + 10 max(0, P95 TV / 60 deg - 1) + 10 max(0, P95 max|dD| / 20 deg - 1), equal weights.
# Training: J 42.88, mean success 63.7%; validation (seed 777): J 43.16, mean success 63.3%.
# Load: p15035 study --battery FILE --params DIR; controller node: --ros-args --params-file FILE.
controller:
  ros__parameters:
    law: pid
    pid_time_constant_s: 0.747085693550317
    pid_kp_s: 0.209384031754155
    pid_ki: 1.2481284659193763
    pid_ff_s: 0.48617924031579457

# Tuned by p15035 tune --battery config/scenarios/battery_flight_x8_50hz.yaml --budget 60 (differential evolution, 56 evaluations)
# on 24 runs of each training family, seed 15035. Objective mean over training families of 100 (1 - success) + 20 P95 RMS after settling [deg] + 10 max(0, P95 TV / 60 deg - 1) + 10 max(0, P95 max|dD| / 20 deg - 1), equal weights.
# Training: J 68.8, mean success 54.2%; validation (seed 777): J 66.35, mean success 55.8%.
# Load: p15035 study --battery FILE --params DIR; controller node: --ros-args --params-file FILE.
controller:
  ros__parameters:
    law: pid
    pid_time_constant_s: 0.3389957348862307
    pid_kp_s: 0.3785949677642454
    pid_ki: 1.0271628221119877
    pid_ff_s: 0.24027610901303376

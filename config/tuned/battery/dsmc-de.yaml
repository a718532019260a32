# Tuned by p15035 tune --battery config/scenarios/battery.yaml --budget 120 (differential evolution, 120 evaluations)
# on 32 runs of each training family, seed 15035. Objective J = mean over training families of 100 (1 - success) + 20 P95 RMS after settling [deg] + 10 max(0, P95 TV / 60 deg - 1) + 10 max(0, P95 max|dD| / 20 deg - 1), equal weights.
# Training: J 46.93, mean success 60.2%; validation (seed 777): J 47.43, mean success 59.8%.
# Load: p15035 study --battery FILE --params DIR; controller node: --ros-args --params-file FILE.
controller:
  ros__parameters:
    law: dsmc-de
    q_per_s: 0.6438254171734594
    eps: 0.17281805102551662
    sliding_poles:
    - 0.7268210338681893
    - 0.7268210338681893
    - 0.7268210338681893
    de_filter_pole: 0.14455064114441973

# Tuned by p15035 tune --battery config/scenarios/battery.yaml --budget 120 (differential evolution, 112 evaluations)
# on 32 runs of each training family, seed 15035. Objective J = mean over training families of 100 (1 - success) + 20 P95 RMS after settling [deg] + 10 max(0, P95 TV / 60 deg - 1) + 10 max(0, P95 max|dD| / 20 deg - 1), equal weights.
# Training: J 43.47, mean success 63.3%; validation (seed 777): J 43.27, mean success 63.3%.
# Load: p15035 study --battery FILE --params DIR; controller node: --ros-args --params-file FILE.
controller:
  ros__parameters:
    law: dsmc-sta
    q_per_s: 3.3316461558075314
    sta_k1: 8.987605381008345
    sta_k2: 0.0025031292442821043
    sliding_poles:
    - 0.33375986774244903
    - 0.9083625710164398
    - 0.9083625710164398
    boundary_layer: 2.2177554220137945
    disturbance_var_deg2: 0.010039249022036848

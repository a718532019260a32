# Tuned by p15035 tune --battery config/scenarios/battery_x8.yaml --budget 80 (differential evolution, 70 evaluations)
# on 24 runs of each training family, seed 15035. Objective J = mean over training families of 100 (1 - success) + 20 P95 RMS after settling [deg] + 10 max(0, P95 TV / 60 deg - 1) + 10 max(0, P95 max|dD| / 20 deg - 1), equal weights.
# Training: J 44.25, mean success 63.0%; validation (seed 777): J 45.59, mean success 61.5%.
# Load: p15035 study --battery FILE --params DIR; controller node: --ros-args --params-file FILE.
controller:
  ros__parameters:
    law: dsmc-kf
    q_per_s: 3.2479585321859337
    eps: 2.248647852599021
    sliding_poles:
    - 0.9995
    - 0.48055567694748197
    - 0.48055567694748197
    boundary_layer: 1.3863185216473433
    disturbance_var_deg2: 0.0014274693068765739
    process_var_deg2: 0.020425134677353123

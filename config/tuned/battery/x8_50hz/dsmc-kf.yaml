# Tuned by p15035 tune --battery config/scenarios/battery_flight_x8_50hz.yaml --budget 60 (differential evolution, 48 evaluations)
# on 24 runs of each training family, seed 15035. Objective mean over training families of 100 (1 - success) + 20 P95 RMS after settling [deg] + 10 max(0, P95 TV / 60 deg - 1) + 10 max(0, P95 max|dD| / 20 deg - 1), equal weights.
# Training: J 70.65, mean success 53.3%; validation (seed 777): J 70, mean success 53.3%.
# Load: p15035 study --battery FILE --params DIR; controller node: --ros-args --params-file FILE.
controller:
  ros__parameters:
    law: dsmc-kf
    sliding_poles:
    - 0.9999499887464363
    - 0.9225190009621935
    - 0.9225190009621935
    q_per_s: 3.2553172816121383
    eps: 3.335391208554147
    boundary_layer: 0.6984399757430853
    process_var_deg2: 0.00015980908307266793
    disturbance_var_deg2: 0.005002884905856119
    disturbance_rate_var_deg2: 0.00000046788552103334477

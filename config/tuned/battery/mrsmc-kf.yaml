# Tuned by p15035 tune --battery config/scenarios/battery.yaml --budget 120 (differential evolution, 120 evaluations)
# on 32 runs of each training family, seed 15035. Objective mean over training families of 100 (1 - success) + 20 P95 RMS after settling [deg] + 10 max(0, P95 TV / 60 deg - 1) + 10 max(0, P95 max|dD| / 20 deg - 1), equal weights.
# Training: J 42.02, mean success 66.4%; validation (seed 777): J 45.7, mean success 62.5%.
# Load: p15035 study --battery FILE --params DIR; controller node: --ros-args --params-file FILE.
controller:
  ros__parameters:
    law: mrsmc-kf
    sliding_poles:
    - 0.27707916788732684
    - 0.8711983774935477
    - 0.8711983774935477
    reference_poles:
    - 0.9044
    - 0.5736340321860132
    - 0.5736340321860132
    - 0.5736340321860132
    phi_r: 0.3792533790032602
    reaching_boost: 0.6183821527508327
    reaching_width: 1.802331785962907
    compensation_pole: 0.8432457793587098
    process_var_deg2: 0.01253889309027122
    disturbance_var_deg2: 0.528682120786842
    disturbance_rate_var_deg2: 0.0000023670211342142762

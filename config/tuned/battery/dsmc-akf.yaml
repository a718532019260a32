# Tuned by p15035 tune --battery config/scenarios/battery.yaml --budget 120 (differential evolution, 120 evaluations)
# on 32 runs of each training family, seed 15035. Objective mean over training families of 100 (1 - success) + 20 P95 RMS after settling [deg] + 10 max(0, P95 TV / 60 deg - 1) + 10 max(0, P95 max|dD| / 20 deg - 1), equal weights.
# Training: J 42.83, mean success 62.5%; validation (seed 777): J 43.98, mean success 61.3%.
# Load: p15035 study --battery FILE --params DIR; controller node: --ros-args --params-file FILE.
controller:
  ros__parameters:
    law: dsmc-akf
    sliding_poles:
    - 0.580351612209942
    - 0.8360941749168944
    - 0.8360941749168944
    q_per_s: 0.813180427078549
    eps: 5.1406570924552835
    boundary_layer: 1.4678140774916315
    adapt_authority: 0.7480486032978997
    adapt_authority_up: 0.2659504064058976
    adapt_window_s: 1.768026445046998
    adapt_snr_half: 2.238488142287276
    process_var_deg2: 0.06389520803550096
    disturbance_var_deg2: 0.0256776308018671
    disturbance_rate_var_deg2: 0.000000077477772912356

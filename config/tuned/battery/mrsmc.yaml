# Tuned by p15035 tune --battery config/scenarios/battery.yaml --budget 120 (differential evolution, 120 evaluations)
# on 32 runs of each training family, seed 15035. Objective J = mean over training families of 100 (1 - success) + 20 P95 RMS after settling [deg] + 10 max(0, P95 TV / 60 deg - 1) + 10 max(0, P95 max|dD| / 20 deg - 1), equal weights.
# Training: J 44.72, mean success 62.1%; validation (seed 777): J 45.81, mean success 60.9%.
# Load: p15035 study --battery FILE --params DIR; controller node: --ros-args --params-file FILE.
controller:
  ros__parameters:
    law: mrsmc
    phi_r: 0.7988770795516258
    sliding_poles:
    - 0.3385458362331858
    - 0.3385458362331858
    - 0.3385458362331858
    reference_poles:
    - 0.9044
    - 0.8490728618692962
    - 0.8490728618692962
    - 0.8490728618692962

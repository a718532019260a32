# Tuned by p15035 tune --battery config/scenarios/battery.yaml --budget 120 (differential evolution, 120 evaluations)
# on 32 runs of each training family, seed 15035. Objective J = mean over training families of 100 (1 - success) + 20 P95 RMS after settling [deg] + 10 max(0, P95 TV / 60 deg - 1) + 10 max(0, P95 max|dD| / 20 deg - 1), equal weights.
# Training: J 52.25, mean success 58.6%; validation (seed 777): J 51.6, mean success 59.8%.
# Load: p15035 study --battery FILE --params DIR; controller node: --ros-args --params-file FILE.
controller:
  ros__parameters:
    law: dsmc
    q_per_s: 1.0984318983664414
    eps: 0.16957581633418073
    sliding_poles:
    - 0.4418011971712275
    - 0.4418011971712275
    - 0.4418011971712275

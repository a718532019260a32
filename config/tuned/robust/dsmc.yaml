# Tuned by p15035 tune --scenario config/scenarios/robust.yaml --budget 200 (differential evolution, 192 evaluations)
# on 300 training runs, seed 15035. Objective J = 100 (1 - success) + P95 RMS error [deg] + 10 max(0, P95 TV dD / 60 - 1) + 10 max(0, P95 max|dD| / 20 - 1)
# Training: J 13.58, success 90.3%, P95 RMS 1.275 deg, P95 TV 75.82 deg, P95 max|dD| 11.98 deg.
# Load: p15035 simulate/montecarlo --params FILE; controller node: --ros-args --params-file FILE.
controller:
  ros__parameters:
    law: dsmc
    q_per_s: 0.28860194150740437
    eps: 1.8584945984327441
    sliding_poles:
    - 0.3043952781632909
    - 0.3043952781632909
    - 0.3043952781632909

# Tuned by p15035 tune --scenario config/scenarios/robust.yaml --budget 200 (differential evolution, 192 evaluations)
# on 300 training runs, seed 15035. Objective J = 100 (1 - success) + P95 RMS error [deg] + 10 max(0, P95 TV dD / 60 - 1) + 10 max(0, P95 max|dD| / 20 - 1)
# Training: J 19.55, success 86.0%, P95 RMS 1.387 deg, P95 TV 84.99 deg, P95 max|dD| 4.608 deg.
# Load: p15035 simulate/montecarlo --params FILE; controller node: --ros-args --params-file FILE.
controller:
  ros__parameters:
    law: mrsmc
    phi_r: 0.7943095076000996
    sliding_poles:
    - 0.2725569370220003
    - 0.2725569370220003
    - 0.2725569370220003
    reference_poles:
    - 0.9044
    - 0.6556137610408347
    - 0.6556137610408347
    - 0.6556137610408347

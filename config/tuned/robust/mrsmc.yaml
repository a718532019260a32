# Tuned by p15035 tune --scenario config/scenarios/robust.yaml --budget 600 (differential evolution, 585 evaluations)
# on 300 training runs, seed 15035. Objective J = 100 (1 - success) + P95 RMS error [deg] + 10 max(0, P95 TV dD / 60 - 1) + 10 max(0, P95 max|dD| / 20 - 1)
# Training: J 19.49, success 85.3%, P95 RMS 2.047 deg, P95 TV 76.63 deg, P95 max|dD| 2.365 deg.
# Load: p15035 simulate/montecarlo --params FILE; controller node: --ros-args --params-file FILE.
controller:
  ros__parameters:
    law: mrsmc
    phi_r: 0.8050664778550903
    sliding_poles:
    - 0.28131059884314324
    - 0.28131059884314324
    - 0.28131059884314324
    reference_poles:
    - 0.9044
    - 0.8442987986984947
    - 0.8442987986984947
    - 0.8442987986984947

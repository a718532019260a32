# Tuned by p15035 tune --scenario config/scenarios/robust.yaml --budget 600 (differential evolution, 585 evaluations)
# on 300 training runs, seed 15035. Objective J = 100 (1 - success) + P95 RMS error [deg] + 10 max(0, P95 TV dD / 60 - 1) + 10 max(0, P95 max|dD| / 20 - 1)
# Training: J 39.94, success 63.7%, P95 RMS 1.022 deg, P95 TV 75.52 deg, P95 max|dD| 19.95 deg.
# Load: p15035 simulate/montecarlo --params FILE; controller node: --ros-args --params-file FILE.
controller:
  ros__parameters:
    law: lqr
    lqr_q_roll: 7.965755659576668
    lqr_q_int: 0.004200752804996524
    lqr_q_state: 0.00000004766851325202019

# Tuned by p15035 tune --scenario config/scenarios/robust.yaml --budget 200 (differential evolution, 192 evaluations)
# on 300 training runs, seed 15035. Objective J = 100 (1 - success) + P95 RMS error [deg] + 10 max(0, P95 TV dD / 60 - 1) + 10 max(0, P95 max|dD| / 20 - 1)
# Training: J 40.37, success 64.7%, P95 RMS 1.007 deg, P95 TV 80.5 deg, P95 max|dD| 21.22 deg.
# Load: p15035 simulate/montecarlo --params FILE; controller node: --ros-args --params-file FILE.
controller:
  ros__parameters:
    law: lqr
    lqr_q_roll: 9.41936063091787
    lqr_q_int: 0.008771273804235853
    lqr_q_state: 5.105099086986316e-09

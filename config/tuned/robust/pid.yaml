# Tuned by p15035 tune --scenario config/scenarios/robust.yaml --budget 200 (differential evolution, 192 evaluations)
# on 300 training runs, seed 15035. Objective J = 100 (1 - success) + P95 RMS error [deg] + 10 max(0, P95 TV dD / 60 - 1) + 10 max(0, P95 max|dD| / 20 - 1)
# Training: J 3.619, success 97.7%, P95 RMS 1.286 deg, P95 TV 47.17 deg, P95 max|dD| 9.856 deg.
# Load: p15035 simulate/montecarlo --params FILE; controller node: --ros-args --params-file FILE.
controller:
  ros__parameters:
    law: pid
    pid_time_constant_s: 0.9473453067746217
    pid_kp_s: 0.5417636833130259
    pid_ki: 1.2310471355793722
    pid_ff_s: 0.13041921732444162

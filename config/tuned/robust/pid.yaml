# Tuned by p15035 tune --scenario config/scenarios/robust.yaml --budget 600 (differential evolution, 600 evaluations)
# on 300 training runs, seed 15035. Objective J = 100 (1 - success) + P95 RMS error [deg] + 10 max(0, P95 TV dD / 60 - 1) + 10 max(0, P95 max|dD| / 20 - 1)
# Training: J 2.589, success 98.7%, P95 RMS 1.256 deg, P95 TV 54.11 deg, P95 max|dD| 11.35 deg.
# Load: p15035 simulate/montecarlo --params FILE; controller node: --ros-args --params-file FILE.
controller:
  ros__parameters:
    law: pid
    pid_time_constant_s: 0.9472776339698903
    pid_kp_s: 0.5730623982795101
    pid_ki: 1.274414260328009
    pid_ff_s: 0.23070436676069034

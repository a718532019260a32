# Tuned by p15035 tune --scenario config/scenarios/robust.yaml --budget 600 (differential evolution, 585 evaluations)
# on 300 training runs, seed 15035. Objective J = 100 (1 - success) + P95 RMS error [deg] + 10 max(0, P95 TV dD / 60 - 1) + 10 max(0, P95 max|dD| / 20 - 1)
# Training: J 17.44, success 87.3%, P95 RMS 1.292 deg, P95 TV 80.91 deg, P95 max|dD| 12.55 deg.
# Load: p15035 simulate/montecarlo --params FILE; controller node: --ros-args --params-file FILE.
controller:
  ros__parameters:
    law: dsmc
    q_per_s: 0.27444657831765795
    eps: 1.8435580475997992
    sliding_poles:
    - 0.28140709121368745
    - 0.28140709121368745
    - 0.28140709121368745

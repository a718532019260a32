# Tuned by p15035 tune --scenario config/scenarios/robust.yaml --budget 600 (differential evolution, 600 evaluations)
# on 300 training runs, seed 15035. Objective J = 100 (1 - success) + P95 RMS error [deg] + 10 max(0, P95 TV dD / 60 - 1) + 10 max(0, P95 max|dD| / 20 - 1)
# Training: J 9.787, success 91.7%, P95 RMS 1.454 deg, P95 TV 33.89 deg, P95 max|dD| 3.605 deg.
# Load: p15035 simulate/montecarlo --params FILE; controller node: --ros-args --params-file FILE.
controller:
  ros__parameters:
    law: dsmc-de
    q_per_s: 0.32708777534670785
    eps: 0.10033648334875322
    sliding_poles:
    - 0.5646297318261702
    - 0.5646297318261702
    - 0.5646297318261702
    de_filter_pole: 0.7681681706290726

# Tuned by p15035 tune --scenario config/scenarios/robust.yaml --budget 200 (differential evolution, 192 evaluations)
# on 300 training runs, seed 15035. Objective J = 100 (1 - success) + P95 RMS error [deg] + 10 max(0, P95 TV dD / 60 - 1) + 10 max(0, P95 max|dD| / 20 - 1)
# Training: J 11.25, success 91.7%, P95 RMS 1.684 deg, P95 TV 67.42 deg, P95 max|dD| 2.784 deg.
# Load: p15035 simulate/montecarlo --params FILE; controller node: --ros-args --params-file FILE.
controller:
  ros__parameters:
    law: dsmc-de
    q_per_s: 0.29990456565840073
    eps: 0.7385688957619034
    sliding_poles:
    - 0.7060579778100693
    - 0.7060579778100693
    - 0.7060579778100693
    de_filter_pole: 0.16390424796238262

# Tuned by p15035 tune --scenario config/scenarios/robust.yaml --budget 200 (differential evolution, 198 evaluations)
# on 300 training runs, seed 15035. Objective J = 100 (1 - success) + P95 RMS error [deg] + 10 max(0, P95 TV dD / 60 - 1) + 10 max(0, P95 max|dD| / 20 - 1)
# Training: J 1.693, success 99.7%, P95 RMS 1.359 deg, P95 TV 26.01 deg, P95 max|dD| 4.346 deg.
# Load: p15035 simulate/montecarlo --params FILE; controller node: --ros-args --params-file FILE.
controller:
  ros__parameters:
    law: dsmc-hold
    q_per_s: 4.21518735131793
    eps: 0.6980096426650202
    sliding_poles:
    - 0.582406231169148
    - 0.8661667639979562
    - 0.8661667639979562
    boundary_layer: 0.8919581919894801
    disturbance_var_deg2: 0.02834219124127018
    process_var_deg2: 0.04155783252859694
    hold_filter_pole: 0.8647451134338108
    hold_gain: 0.6144626267649774

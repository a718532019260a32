# Tuned by p15035 tune --battery config/scenarios/battery_x8.yaml --budget 80 (differential evolution, 72 evaluations)
# on 24 runs of each training family, seed 15035. Objective mean over training families of 100 (1 - success) + 20 P95 RMS after settling [deg] + 10 max(0, P95 TV / 60 deg - 1) + 10 max(0, P95 max|dD| / 20 deg - 1), equal weights.
# Training: J 44.74, mean success 62.0%; validation (seed 777): J 46.07, mean success 60.4%.
# Load: p15035 study --battery FILE --params DIR; controller node: --ros-args --params-file FILE.
controller:
  ros__parameters:
    law: dsmc-akf
    sliding_poles:
    - 0.9995
    - 0.826151176032079
    - 0.826151176032079
    q_per_s: 3.287568854119095
    eps: 1.971940589161946
    boundary_layer: 0.5450938026105729
    adapt_authority: 0.3880737733135905
    adapt_authority_up: 0.9452547533391917
    adapt_window_s: 24.19718778162676
    adapt_snr_half: 0.8665285076854364
    process_var_deg2: 0.0002635332699669756
    disturbance_var_deg2: 0.006410849605644475
    disturbance_rate_var_deg2: 0.000000015056614608035246

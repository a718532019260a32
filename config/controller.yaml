# Defaults of the controller node (p15035_autopilot controller). Units in the names.
/**/controller:
  ros__parameters:
    law: dsmc-kf              # default: the battery study's (docs/study.md); dsmc | mrsmc | dsmc-de | pid | lqr | dsmc-kf | dsmc-hold | dsmc-sta
    model: printed            # design model: printed (5) | factored (3)-(4)
    estimator: kalman         # kalman | reconstruct
    q_per_s: 0.4              # Gao reaching rate q [1/s]; 1 - q*tau_s > 0
    eps: 0.3                  # Gao switching gain, > 0
    tau_s: 0.2                # sample period [s] (the model's; read only)
    sliding_poles: [0.5, 0.5, 0.5]
    surface: place            # place | lq
    reference_poles: [0.9044, 0.6, 0.6, 0.6]   # MR-SMC reference model
    phi_r: 0.5                # MR-SMC reaching pole, 0 < phi_r < 1
    de_filter_pole: 0.0       # dsmc-de disturbance-estimate filter pole
    boundary_layer: 0.0       # dsmc-kf boundary layer (0: sgn(s))
    capture_band_deg: 0.3     # dsmc-hold: hold after |roll error| < this for capture_time_s
    release_band_deg: 1.0     # dsmc-hold: capture again beyond this [deg]
    capture_time_s: 1.0
    hold_filter_pole: 0.9     # dsmc-hold: disturbance-estimate low-pass pole in full hold
    hold_gain: 0.5            # dsmc-hold: feedback scale in full hold
    hold_ramp_s: 2.0          # dsmc-hold: hold reaches full strength over this [s]
    sta_k1: 1.0               # dsmc-sta: super-twisting proportional gain (implicit)
    sta_k2: 0.5               # dsmc-sta: super-twisting integral gain
    process_var_deg2: 0.01
    measurement_var_deg2: 0.04
    disturbance_var_deg2: 0.001
    elevon_limit_deg: 25.0    # per-surface deflection limit [deg]
    trim_deg: 0.0             # elevon average dA held for pitch trim [deg]
    pid_time_constant_s: 0.6  # pid: roll-angle loop time constant [s]
    pid_kp_s: 0.1             # pid: rate P gain [deg dD per deg/s]
    pid_ki: 0.3               # pid: rate I gain [deg dD per deg]
    pid_kd_s2: 0.0            # pid: rate D gain [deg dD per deg/s^2]
    pid_ff_s: 0.4             # pid: rate feed-forward [deg dD per deg/s]
    pid_integrator_limit_deg: 5.0
    pid_max_rate_deg_s: 60.0
    lqr_q_roll: 1.0           # lqr weights: roll error, its integral, model state, input
    lqr_q_int: 0.03
    lqr_q_state: 1.0e-06
    lqr_r_input: 1.0
    trigger: timer            # timer (5 Hz on the node clock) | imu (one step per imu sample)
    imu_qos: sensor_data      # sensor_data (best effort, MAVROS) | reliable
    reference_ack_topic: ''   # echo each reference here for a lockstep plant_sim ('' none)
    state_timeout_s: 0.5      # older state is stale
    reference_timeout_s: 1.0  # an older roll/heading reference: wings level, WARN (0: never)
    hold_s: 1.0               # hold the last good command this long, then neutral
    max_roll_deg: 60.0        # |roll| beyond this is out of range
    max_roll_reference_deg: 30.0
    heading_loop: false       # heading_reference -> bank-limited roll reference
    heading_gain: 1.0         # roll reference per heading error [deg/deg]
    heading_integral_gain_per_s: 0.0
    heading_bank_limit_deg: 20.0
    yaw_origin_rad: 1.5707963267948966   # ENU yaw of psi = 0 (north)
    autostart: false          # true: configure and activate at start-up (main job, launch)
    deactivate_ramp_s: 1.0    # deactivate / disengage: dD ramps to neutral within this [s]

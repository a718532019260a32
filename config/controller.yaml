# Defaults of the controller node (p15035_autopilot controller), generated from the
# declarations by tools/parameter_table.py: do not edit. Units in the names.
/**:
  ros__parameters:
    law: dsmc-kf  # the control law (a name of the LAWS registry)
    model: printed  # design model: printed (5), factored (3)-(4) or a model YAML file (p15035 identify), checked when the law is designed
    estimator: kalman  # state estimate the law runs on (true: simulation only)
    tau_s: 0.2  # sample period [s]
    process_var_deg2: 0.01  # variance of white noise entering with dD [deg^2]
    measurement_var_deg2: 0.04  # variance of the noise on each of phi and psi [deg^2]
    disturbance_var_deg2: 0.001  # random-walk variance of the matched disturbance per sample (0: no disturbance state) [deg^2]
    disturbance_rate_var_deg2: 0.0  # random-walk variance of the matched disturbance change per sample (0: a constant-disturbance model, > 0: d and d-dot) [deg^2]
    elevon_limit_deg: 25.0  # per-surface deflection limit (inf: none) [deg]
    trim_deg: 0.0  # elevon average dA held for pitch trim [deg]
    sliding_poles: [0.5, 0.5, 0.5]  # poles of the ideal sliding mode (n - 1 of them), inside the unit circle
    surface: place  # sliding-surface design: pole placement or LQ-optimal
    q_per_s: 0.4  # Gao's exponential reaching rate q (17) [1/s]
    eps: 0.3  # Gao switching gain (17), in units of the sliding variable per second
    reference_poles: [0.9044, 0.6, 0.6, 0.6]  # reference-model poles (n), inside the unit circle
    phi_r: 0.5  # linear reaching-law pole (34)
    de_filter_pole: 0.0  # low-pass pole of the one-step disturbance estimate (0: unfiltered)
    pid_time_constant_s: 0.6  # roll-angle loop time constant (ROLL_TCONST) [s]
    pid_kp_s: 0.1  # rate P gain [deg dD per deg/s] [s]
    pid_ki: 0.3  # rate I gain [deg dD per deg of integrated rate error]
    pid_kd_s2: 0.0  # rate D gain [deg dD per deg/s^2] (0: a 5 Hz rate derivative amplifies noise) [s^2]
    pid_ff_s: 0.4  # rate feed-forward [deg dD per deg/s of rate demand] [s]
    pid_integrator_limit_deg: 5.0  # integrator clamp (IMAX), deg of dD [deg]
    pid_max_rate_deg_s: 60.0  # roll-rate demand limit (RLL_RATE_MAX) [deg/s]
    lqr_q_roll: 1.0  # weight on the roll error [1/deg^2]
    lqr_q_int: 0.03  # weight on the integral of the roll error [1/(deg s)^2]
    lqr_q_state: 0.000001  # weight on every model state (a well-posed Riccati equation)
    lqr_r_input: 1.0  # weight on dD [1/deg^2]
    boundary_layer: 0.0  # width of the saturation replacing sgn(s), in units of the sliding variable (0: sgn)
    capture_band_deg: 0.3  # estimated roll error below which samples count towards the hold mode [deg]
    release_band_deg: 1.0  # estimated roll error beyond which the law returns to capture [deg]
    capture_time_s: 1.0  # time inside capture_band_deg before hold (at least one sample) [s]
    hold_filter_pole: 0.9  # disturbance-estimate low-pass pole in full hold
    hold_gain: 0.5  # feedback scale in full hold (1: no change)
    hold_ramp_s: 2.0  # time over which the hold reaches full strength (at least one sample) [s]
    sta_k1: 1.0  # super-twisting proportional gain k1 (implicit), in units of s^(1/2) per second
    sta_k2: 0.5  # super-twisting integral gain k2, in units of s per second squared (0: no integral)
    reaching_boost: 0.0  # fraction beta by which the reaching pole shrinks far from the surface (0: the linear reaching law (34))
    reaching_width: 1.0  # |sigma| W at which half the reaching boost acts, in units of the sliding variable
    compensation_pole: 0.0  # pole a of the low-pass between the disturbance estimate and the control (0: d_hat itself)
    adapt_authority: 1.0  # fraction of the gain table the schedule may use either side of disturbance_var_deg2 (0: dsmc-kf exactly)
    adapt_authority_up: 1.0  # the same towards larger disturbance variances, as a fraction of adapt_authority (the fast side buys disturbance rejection with control activity)
    adapt_window_s: 5.0  # time constant of the EWMA statistics of the schedule [s]
    adapt_snr_half: 1.5  # disturbance-to-noise ratio z of d_hat at which the schedule sits at disturbance_var_deg2
    adapt_span_dec: 2.0  # decades of disturbance variance either side of disturbance_var_deg2 in the gain table
    trigger: timer  # timer: step at 1/tau_s on the node clock
    imu_qos: sensor_data  # imu subscription QoS: sensor_data (best effort, MAVROS) or reliable
    reference_ack_topic: ''  # echo each reference received (std_msgs/Float64) on this topic: a lockstep plant_sim syncs on it ('' none)
    state_timeout_s: 0.5  # a state older than this is stale [s]
    reference_timeout_s: 1.0  # a roll or heading reference older than this is dropped: wings level (roll reference 0), diagnostics WARN (0: references never expire) [s]
    hold_s: 1.0  # hold the last good command at most this long, then neutral [s]
    max_roll_deg: 60.0  # envelope: |roll| beyond this trips to neutral surfaces (re-engaged 5 deg inside) [deg]
    allow_unqualified_model: false  # fly a model file that carries no passing identification figures (p15035 identify --force, hand-written files)
    max_roll_reference_deg: 30.0  # |roll reference| beyond this is refused [deg]
    heading_loop: false  # steer heading_reference through a bank-limited roll reference
    heading_gain: 1.0  # heading loop: roll reference per heading error [deg/deg]
    heading_integral_gain_per_s: 0.0  # heading loop: integral gain [1/s]
    heading_bank_limit_deg: 20.0  # heading loop: bank limit [deg]
    yaw_origin_rad: 1.5707963267948966  # ENU yaw of psi = 0 (pi/2: north, psi = heading) [rad]
    autostart: false  # configure and activate at start-up (the main job and the launch files)
    deactivate_ramp_s: 1.0  # on deactivate (or ~/engage false) dD ramps to neutral within this time, then nothing is published [s]

# mavlink_bridge parameters. Each value is also the built-in default; see the README
# section "MAVLink bridge (PX4 / ArduPilot)" for what to set on the autopilot.
# sim_vehicle --config reads the output mapping (output_mode ... servo_right) from here.
/**:
  ros__parameters:
    connection_url: 'udpin:127.0.0.1:14550'  # udpin:/udpout:/tcp:HOST:PORT or serial:DEVICE:BAUD
    baud: 57600  # serial baud rate when the URL gives none
    system_id: 1  # our MAVLink system id (ArduPilot rc_override: = SYSID_MYGCS)
    component_id: 191  # our component id (MAV_COMP_ID_ONBOARD_COMPUTER)
    vehicle_system_id: 0  # vehicle system id; 0 locks on the first autopilot heard
    attitude_rate_hz: 5.0  # ATTITUDE rate asked with MAV_CMD_SET_MESSAGE_INTERVAL
    link_timeout_s: 3.0  # no vehicle heartbeat for this long = link lost
    command_timeout_s: 0.5  # an elevons command older than this is not sent
    command_rate_hz: 10.0  # re-send rate of the latest command (RC_OVERRIDE_TIME)
    poll_rate_hz: 100.0  # rate at which the connection is polled
    signing: 'required'  # 'required' (key file needed) or 'disabled'
    signing_key_file: ''  # 32-byte key file (raw or 64 hex digits), mode 600
    signing_link_id: 0  # MAVLink 2 signing link id of our frames
    controller_node: 'controller'  # commands sent only while this managed node is active ('' any)
    require_armed: true  # and only while the vehicle is armed in PX4 OFFBOARD / ArduPilot MANUAL
    output_mode: 'rc_override'  # rc_override | do_set_actuator | actuator_control_target | servo
    elevon_limit_deg: 25.0  # surface limit applied before encoding [deg]
    surface_full_scale_deg: 25.0  # surface deflection at normalised 1 / PWM max [deg]
    left_reversed: false  # left output reversed (normalised value negated)
    right_reversed: false  # right output reversed (normalised value negated)
    left_trim_deg: 0.0  # left deflection at normalised 0 / PWM trim [deg]
    right_trim_deg: 0.0  # right deflection at normalised 0 / PWM trim [deg]
    pwm_min_us: 1000  # PWM at normalised -1 [us]
    pwm_trim_us: 1500  # PWM at normalised 0 [us]
    pwm_max_us: 2000  # PWM at normalised +1 [us]
    rc_roll_channel: 1  # RC channel carrying dD (1..18)
    rc_pitch_channel: 2  # RC channel carrying dA (1..18)
    rc_roll_full_stick_deg: 50.0  # dD at full roll stick [deg]
    rc_pitch_full_stick_deg: 25.0  # dA at full pitch stick [deg]
    rc_roll_reversed: false  # roll channel reversed (default: high PWM = dD > 0 = roll right)
    rc_pitch_reversed: true  # pitch channel reversed (default true: high PWM = stick back = dA < 0, the ArduPilot convention)
    rc_roll_trim_deg: 0.0  # dD at roll trim PWM [deg]
    rc_pitch_trim_deg: 0.0  # dA at pitch trim PWM [deg]
    actuator_set_index: 0  # DO_SET_ACTUATOR param7 (0: Actuator Set 1..6)
    actuator_left: 1  # actuator 1..6 of the set driving the left elevon
    actuator_right: 2  # actuator 1..6 of the set driving the right elevon
    control_group: 0  # SET_ACTUATOR_CONTROL_TARGET group_mlx
    control_left: 0  # control index 0..7 of the left elevon
    control_right: 1  # control index 0..7 of the right elevon
    servo_left: 1  # DO_SET_SERVO output of the left elevon
    servo_right: 2  # DO_SET_SERVO output of the right elevon

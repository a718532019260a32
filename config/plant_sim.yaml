# Defaults of the plant_sim node: the discrete P15035 lateral plant closing the loop.
/**:
  ros__parameters:
    lockstep: false           # true: drive /clock, step only when the command arrived
    rate_hz: 5.0              # real-time sample rate [Hz] (the model's 5 Hz)
    max_steps: 0              # stop stepping after this many samples (0: never)
    exit_when_done: false     # lockstep: exit 0 after max_steps (launch files)
    model: printed            # plant model: printed | factored
    gain_scale: 1.0           # model mismatch: input gain scale
    pole_scale: 1.0           # model mismatch: pole scale
    x0: [0.0, 0.0, 0.0, 0.0]  # initial state
    disturbance_deg: 0.0      # constant matched disturbance on dD [deg]
    disturbance_sine_deg: 0.0 # sinusoidal matched disturbance amplitude [deg]
    disturbance_period_s: 10.0
    noise_deg: 0.0            # output noise standard deviation [deg]
    disturbance_scenario: ''  # scenario YAML: its profiles and fault, run disturbance_run
    disturbance_run: 0
    seed: 0                   # noise seed
    elevon_limit_deg: 30.0    # actuator limit per surface [deg]
    command_timeout_s: 0.5    # an older command is not applied (dD = 0)
    lockstep_timeout_s: 2.0   # wall time to wait for a command (or reference) per step
    lockstep_sync_topics: ['']  # reference topics to wait for after each /clock tick ('' none)
    min_imu_subscribers: 1    # lockstep starts when this many imu readers match
    start_topic: ''           # lockstep: step 0 also waits for std_msgs/Empty here ('' none)
    frame_id: base_link
    yaw_origin_rad: 1.5707963267948966

# Defaults of the jsbsim_sim node: the JSBSim flying wing closing the lateral loop.
jsbsim_sim:
  ros__parameters:
    aircraft: x8              # aircraft name or ROOT/aircraft/NAME/NAME.xml
    fdm_rate_hz: 100.0        # JSBSim rate [Hz], a whole multiple of the sample rate
    turbulence: none          # none | light | moderate | severe (MIL-F-8785C / Tustin)
    seed: 0                   # turbulence seed
    lockstep: false           # true: drive /clock, step only when the command arrived
    rate_hz: 5.0              # real-time sample (imu) rate [Hz]
    max_steps: 0              # stop stepping after this many samples (0: never)
    elevon_limit_deg: 25.0    # unused: the aircraft file gives the surface limits
    command_timeout_s: 0.5    # an older command is not applied (dD = 0)
    lockstep_timeout_s: 2.0   # wall time to wait for a command (or reference) per step
    lockstep_sync_topics: ['']  # reference topics to wait for after each /clock tick ('' none)
    min_imu_subscribers: 1    # sampling starts when this many imu readers match
    frame_id: base_link
    odom_frame_id: map
    yaw_origin_rad: 1.5707963267948966

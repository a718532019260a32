# Defaults of the jsbsim_sim node: the JSBSim flying wing closing the lateral loop
# (the plant_sim loop; see p15035_autopilot/nodes/jsbsim_sim.py).
/**:
  ros__parameters:
    aircraft: x8
    fdm_rate_hz: 100.0
    turbulence: none
    seed: 0
    lockstep: false
    rate_hz: 5.0
    max_steps: 0
    exit_when_done: false
    command_timeout_s: 0.5
    lockstep_timeout_s: 2.0
    lockstep_sync_topics: ['']
    min_imu_subscribers: 1
    start_topic: ''
    frame_id: base_link
    yaw_origin_rad: 1.5707963267948966
    odom_frame_id: map

# The paper's MR-SMC square-wave scenario, lockstep on sim time (used by the main job and
# launch/closed_loop.launch.py on top of each node's defaults). The keys match the node
# in any namespace (/**/controller matches /controller and /wing1/controller).
/**/controller:
  ros__parameters:
    use_sim_time: true
    autostart: true           # a managed node: configure and activate at start-up
    law: mrsmc
    trigger: imu
    imu_qos: reliable
    # plant_sim publishes the state of step k once the controller has the reference of
    # step k (the reference and the state come from two processes: no order between them).
    reference_ack_topic: roll_reference_ack
/**/plant_sim:
  ros__parameters:
    lockstep: true
    max_steps: 400
    lockstep_sync_topics: [roll_reference_ack]
/**/reference:
  ros__parameters:
    use_sim_time: true
    target: roll
    shape: square
    amplitude_deg: 10.0
    period_s: 20.0
/**/recorder:
  ros__parameters:
    use_sim_time: true
/**/live_view:
  ros__parameters:
    use_sim_time: true

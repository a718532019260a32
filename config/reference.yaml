# Defaults of the reference node.
/**:
  ros__parameters:
    target: roll              # roll -> roll_reference | heading -> heading_reference
    shape: square             # none | step | square | doublet | sine
    amplitude_deg: 10.0
    period_s: 20.0            # square/sine period, doublet half width [s]
    start_s: 0.0
    rate_hz: 5.0              # wall-clock publishing rate [Hz] (without use_sim_time)
    min_subscribers: 0        # sim time: answer /clock once this many readers matched
    yaw_origin_rad: 1.5707963267948966

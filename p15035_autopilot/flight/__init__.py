"""Flight dynamics: a JSBSim 6-DOF flying wing flown by the lateral autopilot (issue 10).

Modules: :mod:`.aircraft` (finding and checking aircraft files), :mod:`.jsbsim_plant`
(the JSBSim plant, trim, turbulence), :mod:`.hold` (the longitudinal hold),
:mod:`.excitation` (PRBS and 3-2-1-1 on dD) and :mod:`.fly` (the offline closed loop of
``p15035 fly``). A study layer: no rclpy, no ROS messages.
"""

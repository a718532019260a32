# Status of the lateral (roll) controller of p15035_autopilot, one per control step.

std_msgs/Header header          # stamp of the imu sample the step answers; frame_id unused
string law                      # control law name, e.g. "mrsmc", "dsmc-hold"
string mode                     # failsafe state while active: ok, waiting, hold, neutral; ramp after deactivate
float64 roll_reference_rad      # [rad] roll reference
float64 roll_estimate_rad       # [rad] roll given to the law (the imu roll)
float64 sliding_variable        # sliding variable s of the law (roll error for pid, lqr; NaN: none)
float64 elevon_difference_rad   # [rad] applied elevon difference dD = dL - dR
bool saturated                  # true if the command hit its limit this step
string failsafe_reason          # empty unless the failsafe holds or neutralises

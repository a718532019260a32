# PX4's offboard heartbeat (on ROS 2 /fmu/in/offboard_control_mode): which setpoint an
# offboard computer sends. PX4 needs it at more than 2 Hz to enter or stay in offboard
# mode and fails safe when it stops. Names and types as PX4 v1.17.0 defines them
# (PX4/px4_msgs tag v1.17.0, msg/OffboardControlMode.msg; BSD-3-Clause, (c) PX4
# Development Team). Comments are this package's.

uint64 timestamp   # [us] time since PX4 started

bool position
bool velocity
bool acceleration
bool attitude
bool body_rate
bool thrust_and_torque
bool direct_actuator  # actuator setpoints (ActuatorServos, ActuatorMotors) sent directly

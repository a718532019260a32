# PX4's servo setpoints (uORB actuator_servos; on ROS 2 /fmu/in/actuator_servos, taken
# in offboard mode with OffboardControlMode.direct_actuator). Names, types and constants
# as PX4 v1.17.0 defines them (PX4/px4_msgs tag v1.17.0, msg/ActuatorServos.msg;
# BSD-3-Clause, (c) PX4 Development Team). Comments are this package's.

uint32 MESSAGE_VERSION = 0

uint64 timestamp         # [us] time since PX4 started
uint64 timestamp_sample  # [us] time of the data this setpoint answers

uint8 NUM_CONTROLS = 8
float32[8] control       # [-1, 1] normalised servo positions; NaN: that output disarmed

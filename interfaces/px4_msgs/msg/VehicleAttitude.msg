# PX4's vehicle attitude (uORB vehicle_attitude; on ROS 2 /fmu/out/vehicle_attitude).
# Names, types and constants as PX4 v1.17.0 defines them (PX4/px4_msgs tag v1.17.0,
# msg/VehicleAttitude.msg; BSD-3-Clause, (c) PX4 Development Team): the uXRCE-DDS
# bridge matches types by these. Comments are this package's.

uint32 MESSAGE_VERSION = 0

uint64 timestamp                # [us] time since PX4 started
uint64 timestamp_sample         # [us] time of the sensor data the estimate is from

float32[4] q                    # Hamilton quaternion (w, x, y, z): FRD body -> NED earth
float32[4] delta_q_reset        # change of q at the last estimator reset
uint8 quat_reset_counter        # incremented at each reset

cmake_minimum_required(VERSION 3.8)
project(px4_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)

# The messages the p15035 px4_bridge speaks, a subset of PX4's px4_msgs (PX4 v1.17.0):
# names, fields and constants stay identical to PX4's so that a vehicle's uXRCE-DDS
# bridge (or a full px4_msgs build) matches these types.
rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/ActuatorServos.msg"
  "msg/OffboardControlMode.msg"
  "msg/VehicleAttitude.msg"
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()

cmake_minimum_required(VERSION 3.8)
project(p15035_msgs)

find_package(ament_cmake REQUIRED)
# rosidl_default_generators before the interface dependencies (Kilted's rosidl
# registers the typesupports when it is found).
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/LateralStatus.msg"
  DEPENDENCIES std_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()

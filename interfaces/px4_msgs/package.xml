<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>px4_msgs</name>
  <version>1.17.0</version>
  <description>
    The three PX4 ROS 2 messages p15035_autopilot's px4_bridge speaks (VehicleAttitude in,
    ActuatorServos and OffboardControlMode out), with the names, fields and constants of
    PX4 v1.17.0 (PX4/px4_msgs tag v1.17.0). A ROS 2 workspace with PX4's full px4_msgs
    should use that package instead: the types are the same.
  </description>
  <maintainer email="p15035@example.com">p15035_autopilot maintainers</maintainer>
  <!-- The interface definitions follow PX4's (Copyright (c) PX4 Development Team, BSD-3-Clause). -->
  <license>BSD-3-Clause</license>
  <url type="website">https://github.com/PX4/px4_msgs</url>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>

  <exec_depend>rosidl_default_runtime</exec_depend>

  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>

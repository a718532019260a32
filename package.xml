<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>p15035_autopilot</name>
  <version>0.1.0</version>
  <description>
    Lateral (roll and yaw) autopilot for the P15035 two-elevon flying wing: discrete
    sliding-mode control (Gao reaching law), model-reference SMC, a disturbance-estimating
    DSMC, state estimation, elevon mixing, a plant simulator and a MAVLink bridge.
  </description>
  <maintainer email="maintainers@p15035-autopilot.org">p15035_autopilot maintainers</maintainer>
  <license>Apache-2.0</license>

  <!-- Exactly what the code imports (test/test_lint.py checks it). The Python packages
       without a ROS package come from pip (requirements.txt, requirements-test.txt). -->
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>lifecycle_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>p15035_msgs</exec_depend>
  <exec_depend>px4_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>python3-dask</exec_depend>
  <exec_depend>python3-distributed</exec_depend>
  <exec_depend>python3-foxglove-sdk</exec_depend>
  <exec_depend>python3-jsbsim</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-mcap</exec_depend>
  <exec_depend>python3-mcap-ros2-support</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-orjson</exec_depend>
  <exec_depend>python3-pymavlink</exec_depend>
  <exec_depend>python3-pyulog</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>ament_xmllint</test_depend>
  <test_depend>python3-catkin-pkg</test_depend>
  <test_depend>python3-colcon-core</test_depend>
  <test_depend>python3-colcon-ros</test_depend>
  <test_depend>python3-control</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>python3-mavproxy</test_depend>
  <test_depend>python3-mavsdk</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-rosbags</test_depend>
  <test_depend>python3-websockets</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

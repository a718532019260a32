"""MAVLink side without ROS: link state, signing key files, the simulated vehicle."""

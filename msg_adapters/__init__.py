"""Message adapters: the one place that knows ROS and MAVLink types, units and frames."""

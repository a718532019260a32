"""ROS 2 nodes: thin wiring around the control core."""

"""Helpers shared by the tests: ROS node processes and probes, MAVLink peers."""

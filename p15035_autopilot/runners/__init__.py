"""Runners: multi-process jobs around the nodes (rclpy, subprocesses, recordings)."""

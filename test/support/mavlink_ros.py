"""An in-process rclpy probe for the MAVLink tests (own Context, own domain id)."""

from __future__ import annotations

import os
import time

from diagnostic_msgs.msg import DiagnosticArray
from msg_adapters.ros import diagnostic_values, elevons_to_joint_state
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from sensor_msgs.msg import Imu, JointState


class Probe:
    """Subscribes imu and /diagnostics, publishes elevons; spun by the test."""

    def __init__(self, domain_id: int, name: str = 'mavlink_test_probe') -> None:
        os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
        self.context = Context()
        rclpy.init(context=self.context, domain_id=domain_id)
        self.node = rclpy.create_node(name, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.imus: list[tuple[float, Imu]] = []
        self.diags: list[tuple[float, DiagnosticArray]] = []
        self.on_imu = None
        self.imu_sub = self.node.create_subscription(Imu, 'imu', self._imu, 50)
        self.node.create_subscription(DiagnosticArray, '/diagnostics', self._diag, 50)
        self.elevons = self.node.create_publisher(JointState, 'elevons', 10)

    def _imu(self, msg: Imu) -> None:
        self.imus.append((time.monotonic(), msg))
        if self.on_imu is not None:
            self.on_imu(msg)

    def _diag(self, msg: DiagnosticArray) -> None:
        if msg.status and msg.status[0].name.endswith('mavlink_bridge: link'):
            self.diags.append((time.monotonic(), msg))

    def spin(self, seconds: float = 0.05) -> None:
        end = time.monotonic() + seconds
        while True:
            self.executor.spin_once(timeout_sec=max(0.0, min(0.01, end - time.monotonic())))
            if time.monotonic() >= end:
                return

    def publish_elevons(self, left_deg: float, right_deg: float) -> None:
        self.elevons.publish(elevons_to_joint_state(
            left_deg, right_deg, self.node.get_clock().now().nanoseconds))

    def last_diag(self) -> tuple[int, str, dict]:
        """(level, message, values) of the latest bridge status (level -1: none yet)."""
        if not self.diags:
            return -1, '', {}
        status = self.diags[-1][1].status[0]
        level = status.level[0] if isinstance(status.level, bytes) else int(status.level)
        return level, status.message, diagnostic_values(self.diags[-1][1])

    def wait_subscribed(self, timeout_s: float = 10.0) -> bool:
        """Wait for a bridge that subscribes elevons and publishes imu; False on timeout."""
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            if (self.elevons.get_subscription_count() > 0
                    and self.imu_sub.get_publisher_count() > 0):
                return True
            self.spin(0.05)
        return False

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)

"""Helpers of the ROS integration tests: node processes and an in-test probe node."""

from __future__ import annotations

import os
from pathlib import Path
import time

from p15035_autopilot.runners.processes import Child, executable, ros_arguments, ros_environment
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node


def ros_env(domain_id: int) -> dict:
    """Environment of an isolated loopback graph."""
    return ros_environment(domain_id)


class NodeProcess(Child):
    """A node executable from the venv with its log in ``log_dir`` (default: a temp file)."""

    def __init__(self, name: str, domain_id: int, params: dict | None = None,
                 params_file: Path | None = None, log_dir: Path | None = None):
        log = None if log_dir is None else Path(log_dir) / f'{name}-{domain_id}.log'
        if name == 'controller':
            # A managed node: active at start-up unless a test drives its lifecycle.
            params = {'autostart': True, **(params or {})}
        super().__init__([executable(name), *ros_arguments(params, params_file)], name=name,
                         log=log, env=ros_env(domain_id))

    def sigint(self, timeout_s: float = 10.0) -> int:
        """Stop (SIGINT first, SIGTERM and SIGKILL if needed); the exit code."""
        return self.stop(timeout_s)


class Probe:
    """An in-test rclpy node on its own context and domain, spun on demand."""

    def __init__(self, domain_id: int, name: str = 'probe'):
        os.environ.update({k: v for k, v in ros_env(domain_id).items()
                           if k.startswith(('ROS_', 'RMW_'))})
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = Node(name, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def spin_for(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=max(0.0, min(0.01, end - time.monotonic())))

    def wait_until(self, condition, timeout_s: float, what: str = 'condition') -> float:
        """Spin until ``condition()`` is true; the time it took [s] (AssertionError on timeout)."""
        t0 = time.monotonic()
        while not condition():
            if time.monotonic() - t0 > timeout_s:
                raise AssertionError(f'timed out after {timeout_s} s waiting for {what}')
            self.executor.spin_once(timeout_sec=0.01)
        return time.monotonic() - t0

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)

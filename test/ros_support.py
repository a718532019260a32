"""Helpers of the ROS integration tests: node processes and an in-test probe node."""

from __future__ import annotations

import os
from pathlib import Path
import signal
import subprocess
import sys
import time

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

BIN = Path(sys.executable).parent


def ros_env(domain_id: int) -> dict:
    """Environment of an isolated loopback graph."""
    env = dict(os.environ)
    env.update(ROS_DOMAIN_ID=str(domain_id), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               RMW_IMPLEMENTATION='rmw_fastrtps_cpp', PYTHONUNBUFFERED='1')
    return env


class NodeProcess:
    """A node executable from the venv, stopped with SIGINT."""

    def __init__(self, name: str, domain_id: int, params: dict | None = None,
                 params_file: Path | None = None, log_dir: Path | None = None):
        args = [str(BIN / name), '--ros-args']
        if params_file is not None:
            args += ['--params-file', str(params_file)]
        for key, value in (params or {}).items():
            if isinstance(value, bool):
                value = str(value).lower()
            elif isinstance(value, (list, tuple)):
                value = '[' + ','.join(repr(float(v)) for v in value) + ']'
            args += ['-p', f'{key}:={value}']
        self.log = (log_dir or Path('/tmp')) / f'{name}-{domain_id}-{os.getpid()}.log'
        self._log_file = self.log.open('wb')
        self.proc = subprocess.Popen(args, env=ros_env(domain_id), stdout=self._log_file,
                                     stderr=subprocess.STDOUT)

    def alive(self) -> bool:
        return self.proc.poll() is None

    def sigint(self, timeout_s: float = 10.0) -> int | None:
        """SIGINT and wait; the exit code (None if it had to be killed)."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
        try:
            return self.proc.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
            return None
        finally:
            self._log_file.close()

    def output(self) -> str:
        return self.log.read_text(errors='replace')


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

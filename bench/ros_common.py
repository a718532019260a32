"""Process helpers of the ROS benchmarks: start nodes in an isolated domain, stop them."""

from __future__ import annotations

import os
from pathlib import Path
import signal
import subprocess
import sys
import time

BIN = Path(sys.executable).parent


def ros_env(domain_id: int) -> dict:
    """Environment of the bench processes: own domain, loopback discovery only."""
    if not 90 <= domain_id <= 101:
        raise ValueError('bench ROS_DOMAIN_ID must be in 90..101')
    env = dict(os.environ)
    env.update(ROS_DOMAIN_ID=str(domain_id), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               PYTHONUNBUFFERED='1')
    return env


def start_node(executable: str, params: dict, env: dict) -> subprocess.Popen:
    """Start ``executable --ros-args -p k:=v ...`` from the venv's bin (raise if missing)."""
    exe = BIN / executable
    if not exe.exists():
        raise FileNotFoundError(f'{exe} not found: run `make setup` (the ROS nodes of issue 3 '
                                'must be installed)')
    args = [str(exe), '--ros-args']
    for k, v in params.items():
        if isinstance(v, bool):
            v = 'true' if v else 'false'
        args += ['-p', f'{k}:={v}']
    return subprocess.Popen(args, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True)


def start_floor(kind: str, env: dict, *args: str) -> subprocess.Popen:
    """Start a bare rclpy process of bench/ros_floor.py (``relay``, ``echo-clock``...)."""
    script = Path(__file__).resolve().parent / 'ros_floor.py'
    return subprocess.Popen([sys.executable, str(script), kind, *args], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def stop_node(proc: subprocess.Popen, timeout_s: float = 10.0) -> str:
    """SIGINT, wait, kill if needed; returns the node's output."""
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
    out = proc.stdout.read() if proc.stdout else ''
    return out


class Spinner:
    """The nodes' executor (rclpy's events executor, see p15035_autopilot.nodes.spin) on a node.

    Call it with a timeout [s] to run at most one callback; ``close()`` before
    destroying the node.
    """

    def __init__(self, node) -> None:
        from p15035_autopilot.nodes.spin import freeze_heap, make_executor
        freeze_heap()  # as the nodes do (run_node): no full collection stalls a callback
        self.node = node
        self.executor = make_executor(node.context)
        self.executor.add_node(node)

    def __call__(self, timeout_s: float) -> None:
        self.executor.spin_once(timeout_sec=timeout_s)

    def close(self) -> None:
        self.executor.remove_node(self.node)
        self.executor.shutdown()


def wait_for(condition, timeout_s: float, spin) -> bool:
    """Spin until condition() or the deadline."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if condition():
            return True
        spin(0.05)
    return condition()

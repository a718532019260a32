"""Spinning a node so that SIGINT is always seen.

rclpy's own wake-up on SIGINT is occasionally missed while the executor waits with
no timeout (observed with rclpy 9.1 from the package index: about one SIGINT in
eight left a node waiting forever). Waking every ``WAKE_S`` lets Python run its
pending SIGINT handler, so a node stops within that time and exits 0.
"""

from __future__ import annotations

from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

WAKE_S = 0.1


def spin(node: Node, wake_s: float = WAKE_S) -> None:
    """Spin ``node`` until its context shuts down (KeyboardInterrupt propagates)."""
    executor = SingleThreadedExecutor(context=node.context)
    executor.add_node(node)
    try:
        while node.context.ok():
            executor.spin_once(timeout_sec=wake_s)
    finally:
        executor.remove_node(node)

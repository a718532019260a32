"""Spinning a node so that SIGINT is always seen, and the shared ``main`` of every node.

rclpy's own wake-up on SIGINT is occasionally missed while the executor waits with
no timeout (observed with rclpy 9.1 from the package index: about one SIGINT in
eight left a node waiting forever). Waking every ``WAKE_S`` lets Python run its
pending SIGINT handler, so a node stops within that time and exits 0.

Ctrl-C under ``ros2 launch`` delivers SIGINT twice (the terminal signals the whole
process group, then launch signals each child), so once shutdown has begun a second
SIGINT is ignored instead of interrupting the node's clean-up with a traceback.
"""

from __future__ import annotations

import signal
import sys
from typing import Callable

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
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


def run_node(make_node: Callable[[], Node], name: str, args=None, *,
             config_errors: tuple[type[BaseException], ...] = (ValueError,)) -> int:
    """Init rclpy, spin the node until SIGINT or shutdown, clean up; exit status.

    Returns 0 on SIGINT or external shutdown, 1 when the node refuses its
    configuration (one of ``config_errors``, printed without a traceback).
    """
    rclpy.init(args=args)
    node = None
    status = 0
    try:
        node = make_node()
        spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except config_errors as exc:
        print(f'{name}: {exc}', file=sys.stderr)
        status = 1
    finally:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return status

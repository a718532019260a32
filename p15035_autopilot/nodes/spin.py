"""Spinning a node so that SIGINT always stops it cleanly, and the shared ``main``.

The executor is rclpy's C++ events executor (``rclpy.experimental.EventsExecutor``):
it runs each callback when its event arrives, without rebuilding a wait set of every
entity (parameter services, timers, subscriptions) in Python on each wake-up as the
``SingleThreadedExecutor`` does. ``P15035_EXECUTOR=single`` selects the
``SingleThreadedExecutor`` instead (for comparisons).

Signals: rclpy's own handlers are not installed. Theirs shut the context down from
another thread while the executor runs, and raise KeyboardInterrupt wherever the main
thread is, also inside a callback that the C++ executor is running; with the events
executor that occasionally left a node hanging on SIGINT. Here SIGINT and SIGTERM only
set a flag, checked between callbacks; the executor waits at most ``WAKE_S`` at a time,
so a node stops within that time, tears down in order in the main thread and exits 0.
A second SIGINT during the teardown (``ros2 launch`` + Ctrl-C signals twice: the
terminal's process group, then launch itself) is ignored.
"""

from __future__ import annotations

import gc
import os
import signal
import sys
from typing import Callable

import rclpy
from rclpy._rclpy_pybind11 import RCLError
from rclpy.exceptions import NameValidationException
from rclpy.executors import Executor, ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

WAKE_S = 0.1
EXECUTOR_ENV = 'P15035_EXECUTOR'
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


class StopFlag:
    """Set by SIGINT or SIGTERM (a Python handler: runs between callbacks, never in one)."""

    def __init__(self) -> None:
        self.signal: int | None = None

    def install(self) -> None:
        for sig in STOP_SIGNALS:
            signal.signal(sig, self._on_signal)

    def _on_signal(self, signum, _frame) -> None:
        self.signal = signum

    def __bool__(self) -> bool:
        return self.signal is not None


def make_executor(context) -> Executor:
    """Events executor on ``context`` (``P15035_EXECUTOR=single``: SingleThreadedExecutor)."""
    if os.environ.get(EXECUTOR_ENV, 'events') == 'single':
        return SingleThreadedExecutor(context=context)
    from rclpy.experimental import EventsExecutor
    return EventsExecutor(context=context)


def freeze_heap() -> None:
    """Move every object made so far out of the garbage collector's reach.

    A full collection over rclpy, numpy and scipy's objects takes tens of ms (46 ms
    measured here); after ``gc.freeze()`` the collector only walks what the callbacks
    allocate, so no step stalls behind it.
    """
    gc.collect()
    gc.freeze()


def spin(node: Node, stop: StopFlag, wake_s: float = WAKE_S) -> None:
    """Spin ``node`` until ``stop`` is set, its context shuts down or it sets ``finished``."""
    freeze_heap()
    executor = make_executor(node.context)
    executor.add_node(node)
    try:
        while not stop and node.context.ok() and not getattr(node, 'finished', False):
            executor.spin_once(timeout_sec=wake_s)
    finally:
        executor.remove_node(node)
        executor.shutdown()


def run_node(make_node: Callable[[], Node], name: str, args=None, *,
             config_errors: tuple[type[BaseException], ...] = (ValueError,)) -> int:
    """Init rclpy, spin the node until SIGINT, SIGTERM or shutdown, clean up; exit status.

    Returns 0 on SIGINT, SIGTERM or external shutdown (also when the signal arrives
    while the node is being made), 1 when the node refuses its configuration (one of
    ``config_errors``, printed without a traceback).
    """
    stop = StopFlag()
    stop.install()
    try:
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    except RCLError as exc:  # a bad --ros-args (params file, remap, log level)
        print(f'{name}: ' + ' '.join(str(exc).split()), file=sys.stderr)
        return 1
    node = None
    status = 0
    try:
        node = make_node()
        spin(node, stop)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except config_errors + (NameValidationException,) as exc:
        print(f'{name}: ' + ' '.join(str(exc).split()), file=sys.stderr)
        status = 1
    finally:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return status

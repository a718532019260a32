"""Spinning a node so that SIGINT always stops it cleanly, and the shared ``main``.

The executor is rclpy's C++ events executor (``rclpy.experimental.EventsExecutor``):
it runs each callback when its event arrives, without rebuilding a wait set of every
entity (parameter services, timers, subscriptions) in Python on each wake-up as the
``SingleThreadedExecutor`` does. ``P15035_EXECUTOR=single`` selects the
``SingleThreadedExecutor`` instead (for comparisons).

Signals: the stop flag (:mod:`p15035_autopilot.system.stop`) is installed first, by the
console script before any import of rclpy, else by :func:`run_node`; rclpy's own
handlers are not installed. Theirs shut the context down from
another thread while the executor runs, and raise KeyboardInterrupt wherever the main
thread is, also inside a callback that the C++ executor is running; with the events
executor that occasionally left a node hanging on SIGINT. Here SIGINT and SIGTERM only
set a flag, checked between callbacks; the executor waits at most ``WAKE_S`` at a time,
so a node stops within that time, tears down in order in the main thread and exits 0.
A second SIGINT during the teardown (``ros2 launch`` + Ctrl-C signals twice: the
terminal's process group, then launch itself) is ignored.

Callback exceptions: an exception raised by a callback propagates out of
``spin_once``; :func:`spin` logs it (one line, throttled, with the count), counts it
on the node (``callback_errors``) and goes on spinning. Only the node's making,
i.e. its start-up configuration, can end the process with status 1.
"""

from __future__ import annotations

import gc
import math
import os
from pathlib import Path
import signal
import sys
import time
import traceback
from typing import Callable

import rclpy
from rclpy._rclpy_pybind11 import RCLError
from rclpy.exceptions import NameValidationException
from rclpy.executors import Executor, ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from ..system.stop import install as install_stop_flag
from ..system.stop import NODE_EXIT_AFTER_S, STOP_SIGNALS, StopFlag  # noqa: F401 (re-exported)

WAKE_S = 0.1
EXECUTOR_ENV = 'P15035_EXECUTOR'
ERROR_LOG_THROTTLE_S = 5.0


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
    """Spin ``node`` until ``stop`` is set, its context shuts down or it sets ``finished``.

    An exception from a callback is reported and counted (``node.callback_errors``),
    never the end of the node.
    """
    freeze_heap()
    executor = make_executor(node.context)
    executor.add_node(node)
    if not hasattr(node, 'callback_errors'):
        node.callback_errors = 0
    last_report = -math.inf
    try:
        while not stop and node.context.ok() and not getattr(node, 'finished', False):
            try:
                executor.spin_once(timeout_sec=wake_s)
            except (KeyboardInterrupt, ExternalShutdownException):
                raise
            except Exception as exc:  # noqa: B902 (any callback error: report, go on)
                node.callback_errors += 1
                now = time.monotonic()
                if now - last_report >= ERROR_LOG_THROTTLE_S:
                    last_report = now
                    where = traceback.extract_tb(exc.__traceback__)[-1]
                    print(f'{node.get_name()}: callback error #{node.callback_errors} '
                          f'(ignored): {type(exc).__name__}: {exc} '
                          f'[{Path(where.filename).name}:{where.lineno}]', file=sys.stderr)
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
    stop = install_stop_flag(NODE_EXIT_AFTER_S)  # the console script installed it first
    if stop:
        # Stopped during the imports (on a loaded machine they can take longer than the
        # watchdog leaves): nothing was made, so skip the interpreter's slow shutdown,
        # which the GIL-free watchdog would otherwise end with status 1.
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(0)
    stop.started()  # from here a signal stops the node in order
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

"""The stop flag every executable installs as its first act (standard library only).

SIGINT and SIGTERM only set a flag; the program checks it between callbacks or
steps and stops in order, exit status 0. ``signal.signal`` replaces whatever
disposition the process inherited, so a program started as ``cmd &`` from a
script (SIGINT inherited as ignored) still stops on SIGINT. The console scripts
(:mod:`p15035_autopilot.cli.entry`) install it before importing rclpy, numpy or
scipy, so a signal during those imports is not lost either.

A Python signal handler runs only when the main thread is back in the interpreter;
a main thread stuck in C code (a DDS call that does not return, a teardown that
hangs) would never see the flag. So the signal is also written, by the C-level
handler, to a wake-up socket (``signal.set_wakeup_fd``) that a watcher thread
reads: it sets the flag itself and, with ``exit_after_s``, ends the process with
status 0 (``os._exit``) if it is still there that long after the first signal.

That watcher is a Python thread: it needs the GIL, and a main thread that holds the GIL
inside C code (seen with gdb: ``rcl_node_fini`` in a node's teardown, 1 in 70
simultaneous stops) starves it forever. So the first signal also arms
``faulthandler.dump_traceback_later(exit_after_s + WATCHDOG_MARGIN_S, exit=True)``: a C
thread that needs no GIL, prints every thread's stack to stderr (why the teardown hung)
and ends the process (``_exit(1)``). A teardown that hangs with the GIL released still
ends with status 0 through the watcher, 0.3 s earlier.

A ROS node's executable installs the flag ``starting``: until its node begins (rclpy
init, :meth:`StopFlag.started`) there is nothing to tear down, so a signal during the
imports ends the process at once, status 0, instead of after ``exit_after_s`` (a launch
that stops while its nodes are still importing numpy and scipy: 1.5 s saved).
"""

from __future__ import annotations

import faulthandler
import os
import signal
import socket
import sys
import threading
import time

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)

PARENT_ENV = 'P15035_PARENT_PID'
"""Set by a runner for its children (:mod:`p15035_autopilot.runners.processes`): the child
asks the kernel for SIGTERM when that parent dies (``PR_SET_PDEATHSIG``), so no child
outlives its runner, even one killed with SIGKILL."""
PR_SET_PDEATHSIG = 1

NODE_EXIT_AFTER_S = 1.5
"""A node still running this long after SIGINT/SIGTERM exits 0 at once (its teardown hung)."""

WATCHDOG_MARGIN_S = 0.3
"""The GIL-free watchdog fires this long after the watcher thread would have [s]."""


class StopFlag:
    """Set by SIGINT or SIGTERM (a Python handler: runs between callbacks, never in one)."""

    def __init__(self) -> None:
        self.signal: int | None = None
        self.installed = False
        self.exit_after_s: float | None = None
        self.starting = False  # a signal now ends the process at once (see started)
        self._first_ns: int | None = None

    def install(self, exit_after_s: float | None = None) -> 'StopFlag':
        """Make SIGINT and SIGTERM set this flag, whatever their inherited disposition.

        Parameters
        ----------
        exit_after_s : float or None
            End the process (status 0) this long after the first signal if it is still
            running [s]; None: never (the program stops its own way).
        """
        for sig in STOP_SIGNALS:
            signal.signal(sig, self._on_signal)
        self.exit_after_s = exit_after_s
        reader, writer = socket.socketpair()
        writer.setblocking(False)
        signal.set_wakeup_fd(writer.fileno(), warn_on_full_buffer=False)
        self._sockets = (reader, writer)  # kept open for the life of the process
        threading.Thread(target=self._watch, args=(reader,), name='stop-watcher',
                         daemon=True).start()
        self.installed = True
        return self

    def started(self) -> None:
        """Say that the program has begun what a stop must tear down (rclpy init)."""
        self.starting = False

    def _on_signal(self, signum, _frame) -> None:
        self._set(signum)

    def _set(self, signum: int) -> None:
        if self.signal is None:
            self.signal = signum
            self._first_ns = time.monotonic_ns()
            self._arm_watchdog()

    def _arm_watchdog(self) -> None:
        """Arm the C-level watchdog (no GIL needed) once ``exit_after_s`` is known."""
        if self.exit_after_s is None or self._first_ns is None:
            return
        left_s = self.exit_after_s + WATCHDOG_MARGIN_S - (
            time.monotonic_ns() - self._first_ns) * 1e-9
        stream = sys.__stderr__
        try:
            faulthandler.dump_traceback_later(max(left_s, 0.01), exit=True,
                                              file=stream if stream is not None else 2)
        except (ValueError, OSError, RuntimeError):  # no usable stderr: the watcher remains
            pass

    def _watch(self, reader: socket.socket) -> None:
        """Read the wake-up socket: set the flag, and end a process that does not stop."""
        while True:
            data = reader.recv(64)
            if not data:
                return
            stops = [s for s in data if s in STOP_SIGNALS]
            if not stops:
                continue
            self._set(stops[0])
            if self.starting:  # still importing: nothing to stop in order
                os._exit(0)
            if self.exit_after_s is not None:
                break
        time.sleep(self.exit_after_s)
        print(f'{os.path.basename(sys.argv[0])}: still running {self.exit_after_s} s after '
              f'{signal.Signals(self.signal).name}: exiting', file=sys.stderr, flush=True)
        os._exit(0)

    def __bool__(self) -> bool:
        return self.signal is not None


STOP = StopFlag()
"""The process's flag (installed by :func:`install`)."""


def die_with_parent() -> bool:
    """Arm SIGTERM to this process for when the runner named by :data:`PARENT_ENV` dies.

    The variable is taken out of the environment (a grandchild has another parent).
    The signal is armed on the actual parent (the runner, or a shell between them); if
    the runner is already gone (it died before this call), the stop flag is set at
    once. Returns True when the parent-death signal is armed. Linux only (prctl);
    elsewhere False, and nothing happens.
    """
    value = os.environ.pop(PARENT_ENV, None)
    if not value:
        return False
    try:
        import ctypes
        libc = ctypes.CDLL(None, use_errno=True)
        if libc.prctl(PR_SET_PDEATHSIG, int(signal.SIGTERM), 0, 0, 0) != 0:
            return False
    except (OSError, AttributeError, ValueError):
        return False
    if str(os.getppid()) != value and not _alive(value):
        STOP._set(signal.SIGTERM)  # the runner died before the signal was armed
    return True


def _alive(pid: str) -> bool:
    try:
        os.kill(int(pid), 0)
    except (ValueError, ProcessLookupError):
        return False
    except PermissionError:
        return True
    return True


def install(exit_after_s: float | None = None, starting: bool = False) -> StopFlag:
    """Install :data:`STOP` for SIGINT and SIGTERM (idempotent); return it.

    ``exit_after_s``: see :meth:`StopFlag.install` (a later call can set it). A child of
    a runner also gets its parent's death as SIGTERM (:func:`die_with_parent`).
    ``starting``: a signal ends the process at once (status 0) until
    :meth:`StopFlag.started`.
    """
    if starting:
        STOP.starting = True
    if not STOP.installed:
        STOP.install(exit_after_s)
        die_with_parent()
    elif exit_after_s is not None:
        STOP.exit_after_s = exit_after_s
        STOP._arm_watchdog()  # a signal came before the node said how long it may take
    return STOP

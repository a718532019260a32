"""The stop watchdog ends a process whose main thread holds the GIL in C code (issue 18.6).

The child installs the stop flag with ``exit_after_s``, waits for SIGINT, then blocks the
stop signals and calls ``sleep(30)`` through ``ctypes.PyDLL`` (which keeps the GIL, like
``rcl_node_fini`` did in the hung teardowns): the watcher thread cannot run, so only the
GIL-free faulthandler watchdog can end it, within 2 s of the signal.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time

from p15035_autopilot.system import stop

CHILD = textwrap.dedent("""
    import ctypes, signal, sys, time
    from p15035_autopilot.system.stop import install
    flag = install(exit_after_s={exit_after_s})
    print('up', flush=True)
    while not flag:
        time.sleep(0.01)
    signal.pthread_sigmask(signal.SIG_BLOCK, (signal.SIGINT, signal.SIGTERM))
    ctypes.PyDLL(None).sleep({hold_s})  # holds the GIL: the watcher thread starves
    print('sleep returned', flush=True)
""")


def _run(exit_after_s: float, hold_s: int) -> tuple[int, float, str]:
    child = subprocess.Popen(
        [sys.executable, '-c', CHILD.format(exit_after_s=exit_after_s, hold_s=hold_s)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert child.stdout.readline().strip() == 'up'
        t0 = time.monotonic()
        os.kill(child.pid, signal.SIGINT)
        code = child.wait(timeout=hold_s + 5)
        return code, time.monotonic() - t0, child.stderr.read()
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()


def test_a_teardown_holding_the_gil_still_ends_within_2_s():
    code, elapsed, err = _run(stop.NODE_EXIT_AFTER_S, 30)
    assert elapsed < 2.0, (elapsed, err)
    assert elapsed >= stop.NODE_EXIT_AFTER_S  # not before the teardown had its time
    assert code != 0 and 'Timeout' in err  # faulthandler: the stacks of the hung teardown
    assert 'sleep returned' not in err


def test_the_watchdog_is_not_armed_without_exit_after_s():
    """A runner (exit_after_s None) stops its own way: nothing ends it behind its back."""
    code, elapsed, err = _run(None, 2)
    assert code == 0 and elapsed >= 1.9, (code, elapsed, err)

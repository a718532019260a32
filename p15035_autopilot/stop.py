"""The stop flag every executable installs as its first act (standard library only).

SIGINT and SIGTERM only set a flag; the program checks it between callbacks or
steps and stops in order, exit status 0. ``signal.signal`` replaces whatever
disposition the process inherited, so a program started as ``cmd &`` from a
script (SIGINT inherited as ignored) still stops on SIGINT. The console scripts
(:mod:`p15035_autopilot.entry`) install it before importing rclpy, numpy or
scipy, so a signal during those imports is not lost either.
"""

from __future__ import annotations

import signal

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


class StopFlag:
    """Set by SIGINT or SIGTERM (a Python handler: runs between callbacks, never in one)."""

    def __init__(self) -> None:
        self.signal: int | None = None
        self.installed = False

    def install(self) -> 'StopFlag':
        """Make SIGINT and SIGTERM set this flag, whatever their inherited disposition."""
        for sig in STOP_SIGNALS:
            signal.signal(sig, self._on_signal)
        self.installed = True
        return self

    def _on_signal(self, signum, _frame) -> None:
        self.signal = signum

    def __bool__(self) -> bool:
        return self.signal is not None


STOP = StopFlag()
"""The process's flag (installed by :func:`install`)."""


def install() -> StopFlag:
    """Install :data:`STOP` for SIGINT and SIGTERM (idempotent); return it."""
    if not STOP.installed:
        STOP.install()
    return STOP

"""Input-failure handling of the controller: hold the last good command, then neutral.

A pure state machine (no ROS) so that it can be tested on its own. Times are in
seconds on whatever clock the caller uses (the node clock, honouring sim time).

States
------
``WAITING``
    No good sample yet: surfaces neutral.
``OK``
    Inputs good: the law's command is applied.
``HOLD``
    Inputs bad for less than ``hold_s``: the last good command is held.
``NEUTRAL``
    Inputs bad for ``hold_s`` or more: neutral surfaces (dD = 0, dA = trim).

When good inputs return after ``HOLD`` or ``NEUTRAL``, :meth:`Failsafe.good`
reports that the estimator must be reset before the law resumes.

A command is never held once it is older than ``hold_s`` at the first bad step (the
loop was frozen or silent that long: neutral at once), and a clock that went back
restarts the hold window instead of stretching it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
from typing import Generic, TypeVar

WAITING, OK, HOLD, NEUTRAL = 'WAITING', 'OK', 'HOLD', 'NEUTRAL'

C = TypeVar('C')


@dataclass
class Failsafe(Generic[C]):
    """Hold-then-neutral failsafe.

    Parameters
    ----------
    hold_s : float
        Longest time the last good command is held after inputs go bad [s].
    """

    hold_s: float
    state: str = WAITING
    reason: str = 'no state received yet'
    bad_since_s: float | None = None
    last_good: C | None = field(default=None, repr=False)
    last_good_s: float | None = None

    def __post_init__(self) -> None:
        if not (math.isfinite(self.hold_s) and self.hold_s >= 0):
            raise ValueError(f'hold_s >= 0 failed (hold_s = {self.hold_s})')

    def good(self, command: C, now_s: float | None = None) -> bool:
        """Record a good command (computed at ``now_s``); True if it ends a HOLD or NEUTRAL.

        Call :meth:`recovering` before computing the command to know whether to
        reset; this call then stores the command as the one to hold.
        """
        resumed = self.state in (HOLD, NEUTRAL)
        self.state, self.reason, self.bad_since_s = OK, '', None
        self.last_good, self.last_good_s = command, now_s
        return resumed

    def recovering(self) -> bool:
        """Tell whether good inputs now end a HOLD or NEUTRAL (reset the estimator)."""
        return self.state in (HOLD, NEUTRAL)

    def bad(self, now_s: float, reason: str, neutral: bool = False) -> C | None:
        """Report bad inputs at ``now_s``; return the command to hold, or None for neutral.

        ``neutral``: go NEUTRAL at once (an envelope trip: holding is no option).
        """
        self.reason = reason
        if self.state == WAITING:
            return None
        if self.bad_since_s is None or now_s < self.bad_since_s:  # first bad step, clock back
            self.bad_since_s = now_s
            if self.last_good_s is not None and now_s - self.last_good_s > self.hold_s:
                neutral = True  # the last good command is older than hold_s: a frozen loop
        if (not neutral and self.state in (OK, HOLD)
                and now_s - self.bad_since_s < self.hold_s):
            self.state = HOLD
            return self.last_good
        self.state = NEUTRAL
        return None

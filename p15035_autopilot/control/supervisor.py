"""The controller's supervision: is the state usable, is the reference, are commands flowing.

A pure state machine (no ROS), the node only wires it: it reports each accepted state
(:meth:`Supervisor.state`), each accepted reference (:meth:`Supervisor.reference`), each
command sent (:meth:`Supervisor.commanded`), and asks before every step why the state
cannot be flown (:meth:`Supervisor.state_fault`). The hold-then-neutral decision is the
:class:`~p15035_autopilot.control.failsafe.Failsafe` inside.

Checks, in this order:

1. No state yet, or the state carries an error (a bad quaternion): failsafe.
2. The clock went back (a simulator reset, a looped bag): every age measured on the
   old timeline is meaningless, so neither the state from before the jump nor the
   first one after it (it may be the old stream's last) is flown; the controller holds
   (then neutral after ``hold_s``) until the second state received after the jump.
   A forward jump is judged as now: the state is as old as it looks.
3. The state is older than ``state_timeout_s``: failsafe.
4. The envelope: ``|roll| > max_roll_deg`` trips to NEUTRAL at once, whatever the
   model and the law (holding the command that led out of the envelope would keep
   it going); it re-engages only once ``|roll| <= max_roll_deg - ENVELOPE_HYSTERESIS_DEG``.

References older than ``reference_timeout_s`` give wings level (a WARN, not a
failsafe); a roll reference beyond ``max_roll_reference_deg`` is a failsafe.

Silence: a node that sends no command at all (a stopped /clock, a frozen callback)
runs no step, so the checks above never run. :meth:`Supervisor.silence` judges the
time since the last command on a steady clock: WARN after ``command_gap_warn_s``,
ERROR after ``command_gap_error_s``; never OK.

Times are integers in ns: ``now_ns`` on the node clock (sim time when it runs on
/clock), ``steady_ns`` on a monotonic clock.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
import math

from .failsafe import Failsafe, HOLD, NEUTRAL, OK, WAITING

ENVELOPE_HYSTERESIS_DEG = 5.0
"""After an envelope trip, |roll| must come back this far inside max_roll_deg [deg]."""

LEVELS = ('OK', 'WARN', 'ERROR')
"""Diagnostic levels, in the order of their severity."""


@dataclass(frozen=True)
class Sample:
    """Latest attitude sample: receipt time and stamp [ns], model angles [deg] or an error."""

    received_ns: int
    stamp_ns: int
    phi_deg: float = math.nan
    psi_deg: float = math.nan
    error: str = ''
    index: int = 0  # states received so far, this one included


@dataclass(frozen=True)
class SupervisorLimits:
    """What the supervisor allows (the controller's parameters of the same names).

    Parameters
    ----------
    state_timeout_s : float
        A state older than this is stale [s].
    reference_timeout_s : float
        A reference older than this gives wings level [s]; 0: never.
    hold_s : float
        Longest hold of the last good command before neutral [s].
    max_roll_deg : float
        Envelope: ``|roll|`` beyond this trips to neutral [deg].
    max_roll_reference_deg : float
        ``|roll reference|`` beyond this is refused (failsafe) [deg].
    command_gap_warn_s, command_gap_error_s : float
        No command for this long is WARN, then ERROR, on /diagnostics [s].
    """

    state_timeout_s: float = 0.5
    reference_timeout_s: float = 1.0
    hold_s: float = 1.0
    max_roll_deg: float = 60.0
    max_roll_reference_deg: float = 30.0
    command_gap_warn_s: float = 0.5
    command_gap_error_s: float = 2.0

    def __post_init__(self) -> None:
        for name in ('state_timeout_s', 'hold_s', 'max_roll_deg', 'max_roll_reference_deg',
                     'command_gap_warn_s'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0 or name == 'hold_s' and value == 0):
                raise ValueError(f'{name} > 0 failed ({name} = {value})')
        if not (math.isfinite(self.reference_timeout_s) and self.reference_timeout_s >= 0):
            raise ValueError(f'reference_timeout_s >= 0 failed '
                             f'(reference_timeout_s = {self.reference_timeout_s})')
        if not (math.isfinite(self.command_gap_error_s)
                and self.command_gap_error_s > self.command_gap_warn_s):
            raise ValueError(f'command_gap_error_s > command_gap_warn_s failed '
                             f'({self.command_gap_error_s} <= {self.command_gap_warn_s})')


def command_gaps(tau_s: float) -> dict:
    """Return the silence thresholds [s] (WARN, ERROR) of a loop of period ``tau_s`` [s].

    WARN once 2.5 samples are missing (at least 0.5 s, so that a 5 Hz loop on a
    busy machine is not flagged for one late sample), ERROR after four times that.
    """
    warn = max(2.5 * tau_s, 0.5)
    return {'command_gap_warn_s': warn, 'command_gap_error_s': 4.0 * warn}


class Supervisor:
    """State age, clock jumps, envelope, reference timeout and silence of one controller."""

    def __init__(self, limits: SupervisorLimits) -> None:
        self.limits = limits
        self.failsafe: Failsafe = Failsafe(limits.hold_s)
        self.sample: Sample | None = None
        self.reference_received_ns: int | None = None
        self.reference_note = ''  # why the reference in use is not the one received
        self.clock_jump_s = 0.0  # by how much the clock went back last
        self.clock_jumps = 0
        self._states = 0  # states received
        self._states_at_jump: int | None = None
        self.tripped = False  # envelope trip latched
        self._last_now_ns: int | None = None
        self._last_command_steady_ns: int | None = None
        self._started_steady_ns: int | None = None

    def set_limits(self, limits: SupervisorLimits) -> None:
        """Apply changed limits (a parameter change); the state of the checks stays."""
        self.limits = limits
        self.failsafe.hold_s = limits.hold_s

    def with_changes(self, **changes) -> SupervisorLimits:
        """Return the current limits with ``changes`` (checked)."""
        return replace(self.limits, **changes)

    # --- what the node reports ----------------------------------------------------------

    def observe_clock(self, now_ns: int) -> bool:
        """Note the node clock at a callback; True if it went back since the last one."""
        last, self._last_now_ns = self._last_now_ns, now_ns
        if last is None or now_ns >= last:
            return False
        self.clock_jump_s = (last - now_ns) * 1e-9
        self.clock_jumps += 1
        self._states_at_jump = self._states
        if self.reference_received_ns is not None:
            self.reference_received_ns = now_ns  # its age restarts on the new timeline
        return True

    def state(self, now_ns: int, stamp_ns: int, phi_deg: float = math.nan,
              psi_deg: float = math.nan, error: str = '') -> Sample:
        """Record an accepted state received at ``now_ns`` (or the error that makes it one)."""
        self._states += 1
        self.sample = Sample(now_ns, stamp_ns, phi_deg, psi_deg, error, self._states)
        return self.sample

    def reference(self, now_ns: int) -> None:
        """Record that a valid roll or heading reference arrived at ``now_ns``."""
        self.reference_received_ns = now_ns

    def commanded(self, steady_ns: int) -> None:
        """Record that a command was sent (steady clock)."""
        self._last_command_steady_ns = steady_ns

    # --- the checks ----------------------------------------------------------------------

    def state_fault(self, now_ns: int) -> str:
        """Why the latest state cannot be flown at ``now_ns`` ('' if it can)."""
        s = self.sample
        lim = self.limits
        if s is None:
            return 'no state received yet'
        if s.error:
            return s.error
        if self._states_at_jump is not None and s.index <= self._states_at_jump + 1:
            return (f'clock went back {self.clock_jump_s:.2f} s: holding until a state '
                    'received after the jump arrives')
        age = (now_ns - s.received_ns) * 1e-9
        if age > lim.state_timeout_s:
            return f'state is {age:.2f} s old (state_timeout_s = {lim.state_timeout_s:g})'
        roll = abs(s.phi_deg)
        if self.tripped and roll <= lim.max_roll_deg - ENVELOPE_HYSTERESIS_DEG:
            self.tripped = False
        if roll > lim.max_roll_deg or self.tripped:
            self.tripped = True
            return (f'envelope trip: roll {s.phi_deg:.1f} deg out of range (max_roll_deg = '
                    f'{lim.max_roll_deg:g}; neutral until |roll| <= '
                    f'{lim.max_roll_deg - ENVELOPE_HYSTERESIS_DEG:g})')
        return ''

    def reference_expired(self, now_ns: int) -> bool:
        """Tell (and note why) when the latest reference is older than reference_timeout_s."""
        self.reference_note = ''
        timeout = self.limits.reference_timeout_s
        if timeout <= 0 or self.reference_received_ns is None:
            return False
        age = (now_ns - self.reference_received_ns) * 1e-9
        if age <= timeout:
            return False
        self.reference_note = (f'reference is {age:.2f} s old (reference_timeout_s = '
                               f'{timeout:g}): wings level')
        return True

    def reference_fault(self, ref_deg: float) -> str:
        """Why a roll reference [deg] is refused ('' if accepted)."""
        limit = self.limits.max_roll_reference_deg
        if not (math.isfinite(ref_deg) and abs(ref_deg) <= limit):
            return f'roll reference {ref_deg:.4g} deg out of limits (+-{limit:g} deg)'
        return ''

    # --- the decision --------------------------------------------------------------------

    def recovering(self) -> bool:
        """Tell whether a good step now ends a HOLD or NEUTRAL (reset the estimator)."""
        return self.failsafe.recovering()

    def good(self, command, now_ns: int):
        """Report a good step: ``command`` is flown (returned)."""
        self.failsafe.good(command, now_ns * 1e-9)
        return command

    def bad(self, now_ns: int, reason: str):
        """Report a bad step; return the command to hold, or None for neutral."""
        if self.tripped:
            self.failsafe.bad(now_ns * 1e-9, reason, neutral=True)
            return None
        return self.failsafe.bad(now_ns * 1e-9, reason)

    # --- what /diagnostics says ----------------------------------------------------------

    def silence(self, steady_ns: int) -> tuple[str, str]:
        """Level and reason of the time without a command ('OK', '' while commands flow)."""
        if self._started_steady_ns is None:
            self._started_steady_ns = steady_ns
        last = self._last_command_steady_ns
        since = self._started_steady_ns if last is None else last
        gap = (steady_ns - since) * 1e-9
        lim = self.limits
        if gap <= lim.command_gap_warn_s:
            return 'OK', ''
        what = 'no command sent yet' if last is None else 'no command'
        text = (f'{what} for {gap:.2f} s (clock stopped or no state: command_gap_warn_s '
                f'= {lim.command_gap_warn_s:g}, command_gap_error_s = '
                f'{lim.command_gap_error_s:g})')
        if last is not None and gap > lim.command_gap_error_s:
            return 'ERROR', text
        return 'WARN', text

    def status(self, steady_ns: int) -> tuple[str, str]:
        """Level and message for /diagnostics: the worst of failsafe, reference and silence."""
        fs = self.failsafe
        level = {OK: 'OK', WAITING: 'WARN', HOLD: 'ERROR', NEUTRAL: 'ERROR'}[fs.state]
        message = 'ok' if fs.state == OK else f'{fs.state.lower()}: {fs.reason}'
        if fs.state == OK and self.reference_note:
            level, message = 'WARN', self.reference_note
        quiet_level, quiet = self.silence(steady_ns)
        if quiet and (LEVELS.index(quiet_level) > LEVELS.index(level) or fs.state == OK):
            level, message = quiet_level, quiet
        return level, message

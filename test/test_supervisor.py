"""The controller's supervision without ROS (p15035_autopilot.control.supervisor)."""

import math

from p15035_autopilot.control.failsafe import Failsafe, HOLD, NEUTRAL, OK
from p15035_autopilot.control.supervisor import (command_gaps, ENVELOPE_HYSTERESIS_DEG,
                                                 Supervisor, SupervisorLimits)
import pytest

S = 1_000_000_000  # ns per s
TAU_NS = S // 5


def _flying(t0_s: float = 100.0, **limits) -> tuple[Supervisor, int]:
    """Fly good steps at 5 Hz up to ``t0_s``; the supervisor and the last time [ns]."""
    sup = Supervisor(SupervisorLimits(**limits))
    now = 0
    for k in range(int(t0_s * 5) + 1):
        now = k * TAU_NS
        sup.observe_clock(now)
        sup.state(now, now, 5.0, 0.0)
        assert sup.state_fault(now) == ''
        sup.good(f'cmd{k}', now)
    return sup, now


def _step(sup: Supervisor, now: int, fresh: bool = True, phi: float = 5.0) -> tuple:
    """One step at ``now``: (reason, command or None)."""
    sup.observe_clock(now)
    if fresh:
        sup.state(now, now, phi, 0.0)
    reason = sup.state_fault(now)
    if reason:
        return reason, sup.bad(now, reason)
    return '', sup.good(f'at{now}', now)


def test_a_clock_jump_back_holds_within_one_sample_and_recovers_on_fresh_states():
    sup, now = _flying()
    back = now - 20 * S
    reason, command = _step(sup, back)  # the first sample on the new timeline
    assert sup.failsafe.state == HOLD and command == 'cmd500'
    assert 'clock went back 20.00 s' in reason
    assert sup.clock_jumps == 1
    level, message = sup.status(0)
    assert level == 'ERROR' and 'clock went back' in message
    # The next state received after the jump is fresh: the law resumes (estimator reset).
    assert sup.recovering()
    reason, command = _step(sup, back + TAU_NS)
    assert reason == '' and sup.failsafe.state == OK and command == f'at{back + TAU_NS}'


def test_after_a_jump_back_without_fresh_states_hold_then_neutral():
    sup, now = _flying(hold_s=1.0)
    back = now - 20 * S
    states = [_step(sup, back + k * TAU_NS, fresh=False)[1] for k in range(8)]
    assert states[:5] == ['cmd500'] * 5  # held for hold_s on the new timeline
    assert states[5:] == [None] * 3 and sup.failsafe.state == NEUTRAL


def test_a_forward_jump_is_judged_as_now():
    sup, now = _flying(state_timeout_s=0.5)
    reason, _ = _step(sup, now + 30 * S, fresh=False)
    assert reason.startswith('state is 30.00 s old')
    # a fresh state after the forward jump is flown at once: no jump back, no hold
    assert _step(sup, now + 30 * S + TAU_NS)[0] == ''


def test_after_a_freeze_no_command_older_than_hold_s_is_held():
    """The loop stopped for 7 s (a frozen node): the first bad step is neutral at once."""
    sup, now = _flying(hold_s=1.0)
    reason, command = _step(sup, now + 7 * S, fresh=False)
    assert 'old' in reason and command is None and sup.failsafe.state == NEUTRAL


def test_the_envelope_trips_to_neutral_at_once_with_hysteresis():
    sup, now = _flying(max_roll_deg=60.0)
    reason, command = _step(sup, now + TAU_NS, phi=61.0)
    assert command is None and sup.failsafe.state == NEUTRAL
    assert 'envelope trip' in reason and 'out of range' in reason
    limit = 60.0 - ENVELOPE_HYSTERESIS_DEG
    # back inside 60 but not inside the hysteresis band: still neutral
    assert _step(sup, now + 2 * TAU_NS, phi=limit + 0.1)[1] is None
    assert _step(sup, now + 3 * TAU_NS, phi=-(limit + 0.1))[1] is None
    reason, command = _step(sup, now + 4 * TAU_NS, phi=limit)
    assert reason == '' and command is not None and sup.failsafe.state == OK


def test_silence_is_warn_then_error_never_ok():
    limits = SupervisorLimits(command_gap_warn_s=0.5, command_gap_error_s=2.0)
    sup = Supervisor(limits)
    assert sup.silence(0) == ('OK', '')
    level, text = sup.silence(S)
    assert level == 'WARN' and text.startswith('no command sent yet for 1.00 s')
    assert sup.silence(100 * S)[0] == 'WARN'  # never started: waiting, not an error
    sup.commanded(100 * S)
    sup.state(0, 0, 1.0, 0.0)
    sup.good('c', 0)
    assert sup.status(100 * S + S // 2) == ('OK', 'ok')
    level, message = sup.status(100 * S + int(0.6 * S))
    assert level == 'WARN' and message.startswith('no command for 0.60 s')
    assert sup.status(100 * S + int(2.1 * S))[0] == 'ERROR'
    sup.commanded(103 * S)
    assert sup.status(103 * S) == ('OK', 'ok')


def test_reference_timeout_and_limits():
    sup, now = _flying(reference_timeout_s=1.0, max_roll_reference_deg=30.0)
    sup.reference(now)
    assert not sup.reference_expired(now + S)
    assert sup.reference_expired(now + S + 1) and 'wings level' in sup.reference_note
    assert sup.status(0) == ('WARN', sup.reference_note)
    assert sup.reference_fault(30.0) == '' and 'out of limits' in sup.reference_fault(30.01)
    assert sup.reference_fault(math.nan)
    # a clock jump back restarts the reference's age on the new timeline
    sup.observe_clock(now - 20 * S)
    assert not sup.reference_expired(now - 20 * S + S // 2)


def test_limits_are_checked_and_gaps_follow_the_rate():
    assert command_gaps(0.2) == {'command_gap_warn_s': 0.5, 'command_gap_error_s': 2.0}
    assert command_gaps(1.0)['command_gap_warn_s'] == 2.5
    for bad in ({'state_timeout_s': 0.0}, {'hold_s': -1.0}, {'max_roll_deg': math.inf},
                {'reference_timeout_s': -0.1},
                {'command_gap_warn_s': 1.0, 'command_gap_error_s': 1.0}):
        with pytest.raises(ValueError, match='failed'):
            SupervisorLimits(**bad)
    sup = Supervisor(SupervisorLimits())
    sup.set_limits(sup.with_changes(hold_s=3.0))
    assert sup.failsafe.hold_s == 3.0


def test_failsafe_clock_back_restarts_the_hold_window():
    fs = Failsafe(hold_s=1.0)
    fs.good('c', 10.0)
    assert fs.bad(10.2, 'x') == 'c'
    assert fs.bad(5.0, 'x') == 'c'  # the clock went back: a new window from 5.0
    assert fs.bad(5.99, 'x') == 'c' and fs.bad(6.0, 'x') is None

"""Test the controller's failsafe state machine (p15035_autopilot.control.failsafe)."""

import math

from p15035_autopilot.control.failsafe import Failsafe, HOLD, NEUTRAL, OK, WAITING
import pytest


def test_failsafe_holds_then_goes_neutral_then_recovers():
    fs = Failsafe(hold_s=1.0)
    assert fs.bad(0.0, 'no state') is None and fs.state == WAITING
    assert fs.good('cmd1') is False and fs.state == OK
    assert fs.bad(10.0, 'stale') == 'cmd1' and fs.state == HOLD
    assert fs.bad(10.99, 'stale') == 'cmd1' and fs.state == HOLD
    assert fs.bad(11.0, 'stale') is None and fs.state == NEUTRAL
    assert fs.reason == 'stale'
    assert fs.recovering()
    assert fs.good('cmd2') is True and fs.state == OK and fs.reason == ''
    # a new fault gets a fresh hold window
    assert fs.bad(20.0, 'bad quaternion') == 'cmd2'


def test_failsafe_zero_hold_goes_straight_to_neutral_and_refuses_bad_hold():
    fs = Failsafe(hold_s=0.0)
    fs.good('c')
    assert fs.bad(1.0, 'x') is None and fs.state == NEUTRAL
    with pytest.raises(ValueError, match='hold_s'):
        Failsafe(hold_s=-1.0)
    with pytest.raises(ValueError, match='hold_s'):
        Failsafe(hold_s=math.nan)

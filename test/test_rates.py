"""Loop rates: design values in continuous time (z = exp(sT)), exact at 5 Hz."""

import cmath
import math

from p15035_autopilot.flight.excitation import parse_excitation
from p15035_autopilot.flight.prior import prior_model
from p15035_autopilot.model.rates import check_rate, map_pole, scale_variance
from p15035_autopilot.study.design import design
import pytest

PRIOR = {'roll_rate_gain_deg_s_per_deg': 2.55, 'roll_time_constant_s': 0.169,
         'spiral_time_constant_s': 8.0, 'servo_time_constant_s': 0.1, 'heading_leak_s': 200.0}


def test_map_pole_keeps_the_continuous_pole():
    half = 0.5
    assert map_pole(half, 0.2) is half                       # the very same number at 5 Hz
    assert map_pole(0.0, 0.02) == 0.0
    for z in (0.5, 0.9995, complex(0.42, 0.44)):
        fast = map_pole(z, 0.02)
        assert cmath.log(fast) / 0.02 == pytest.approx(cmath.log(z) / 0.2, rel=1e-12)
        assert map_pole(fast, 0.2, from_tau_s=0.02) == pytest.approx(z, rel=1e-12)
    assert abs(map_pole(-0.5, 0.1)) == pytest.approx(math.sqrt(0.5))
    assert scale_variance(10.0, 0.2) == 10.0 and scale_variance(10.0, 0.02) == pytest.approx(1.0)


def test_check_rate_bounds():
    assert check_rate(5.0) == 0.2 and check_rate(100.0) == 0.01
    for bad in (4.9, 100.5, math.nan, math.inf):
        with pytest.raises(ValueError, match='rate_hz'):
            check_rate(bad)


def test_design_at_5_hz_is_the_papers_and_faster_loops_are_tighter():
    slow, _ = design(prior_model(PRIOR, 18.0, 0.2))
    assert slow['sliding_poles'][1:] == [0.5, 0.5]
    assert slow['phi_r'] == 0.25 and slow['q_per_s'] == 3.75
    assert slow['reference_poles'][1:] == [0.6, 0.6, 0.6]
    # The prior's fastest roll mode is its 0.1 s servo lag: the sliding time constant is
    # T / ln 2 (0.5 per sample) down to a quarter of it, 0.025 s.
    for tau_s, lam in ((0.05, 0.5), (0.02, 0.5), (0.01, math.exp(-0.01 / 0.025))):
        fast, basis = design(prior_model(PRIOR, 18.0, tau_s))
        assert fast['sliding_poles'][1:] == pytest.approx([lam, lam], rel=1e-6)
        # Reference poles on the same design period: the paper's ratio ln 0.6 / ln 0.5.
        for z in fast['reference_poles'][1:]:
            assert math.log(z) / math.log(lam) == pytest.approx(math.log(0.6) / math.log(0.5),
                                                                rel=1e-6)
        # The reaching law keeps the paper's continuous rate (0.25 at 5 Hz by exp(sT)).
        rho = 0.25 ** (tau_s / 0.2)
        assert fast['phi_r'] == pytest.approx(rho)
        assert fast['q_per_s'] == pytest.approx((1 - rho) / tau_s)
        assert -tau_s / math.log(lam) >= 0.025 * (1 - 1e-9)     # never below tau_a / 4
        # The heading pole is found at the fast rates too (the prior's leak, 200 s).
        assert basis['heading_pole'] == pytest.approx(math.exp(-tau_s / 200.0), abs=1e-6)
        assert slow['eps'] == fast['eps'] == 0.3
        # PID: continuous-time gains, scaled by the roll-rate effectiveness (nearly equal).
        assert fast['pid_kp_s'] == pytest.approx(slow['pid_kp_s'], rel=0.1)
    assert basis['design_period_s'] == pytest.approx(math.log(2) * 0.025, rel=1e-6)


def test_excitation_bit_lasts_0_2_s_at_any_rate():
    assert parse_excitation('prbs', tau_s=0.2).hold_steps == 1
    assert parse_excitation('prbs', tau_s=0.02).hold_steps == 10
    assert parse_excitation('prbs:3:2', tau_s=0.02).hold_steps == 2

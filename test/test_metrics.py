"""Metric definitions on signals with known answers."""

import math

import numpy as np
from p15035_autopilot.sim import metrics
from p15035_autopilot.sim.metrics import evaluate, Spec
import pytest

DT = 1e-3
T_END = 30.0
T = np.arange(0.0, T_END, DT)
TC = 1.5                                   # first-order time constant [s]
FIRST_ORDER = 1.0 - np.exp(-T / TC)        # unit step response


def _second_order(zeta, wn=2.0):
    wd = wn * math.sqrt(1 - zeta ** 2)
    phase = math.acos(zeta)
    return 1 - np.exp(-zeta * wn * T) * np.sin(wd * T + phase) / math.sqrt(1 - zeta ** 2)


def test_first_order_settling_rise_overshoot():
    # |y - 1| = exp(-t/T) <= 0.02  <=>  t >= T ln 50.
    assert metrics.settling_time(T, FIRST_ORDER, 1.0)[0] == pytest.approx(
        TC * math.log(50), abs=2 * DT)
    # 10 % at T ln(10/9), 90 % at T ln 10: rise time T ln 9.
    assert metrics.rise_time(T, FIRST_ORDER, 1.0)[0] == pytest.approx(TC * math.log(9), abs=1e-6)
    assert metrics.overshoot_pct(FIRST_ORDER, 1.0)[0] == 0.0


def test_scaled_negative_step_gives_the_same_times():
    y = 5.0 - 15.0 * FIRST_ORDER            # from 5 to -10 deg
    assert metrics.settling_time(T, y, -10.0)[0] == pytest.approx(TC * math.log(50), abs=2 * DT)
    assert metrics.rise_time(T, y, -10.0)[0] == pytest.approx(TC * math.log(9), abs=1e-5)
    assert metrics.overshoot_pct(y, -10.0)[0] == 0.0


def test_second_order_overshoot():
    for zeta in (0.3, 0.5, 0.7):
        expected = 100 * math.exp(-zeta * math.pi / math.sqrt(1 - zeta ** 2))
        assert metrics.overshoot_pct(_second_order(zeta), 1.0)[0] == pytest.approx(
            expected, rel=1e-4)


def test_second_order_settling_is_last_exit_not_first_entry():
    y = _second_order(0.3)
    ts = metrics.settling_time(T, y, 1.0)[0]
    outside = np.abs(y - 1) > 0.02
    last = np.nonzero(outside)[0][-1]
    assert ts == pytest.approx(T[last + 1])
    first_entry = T[np.argmax(~outside & (T > 0.5))]
    assert ts > first_entry + 1.0          # the response re-exits the band after entering


def test_settling_edge_cases():
    t = np.arange(5) * 0.2
    assert metrics.settling_time(t, [0, 1, 1, 1, 1.5], 1.0)[0] == math.inf
    assert metrics.settling_time(t, [0, 1, 1, 1, 1], 1.0)[0] == pytest.approx(0.2)
    assert np.isnan(metrics.settling_time(t, [1, 1, 1, 1, 1], 1.0)[0])   # no step


def test_integral_errors_of_a_decaying_exponential():
    e = np.exp(-T / TC)
    out = metrics.integral_errors(T, e, DT)
    assert out['iae_deg_s'][0] == pytest.approx(TC, abs=DT)          # int e dt = T
    assert out['ise_deg2_s'][0] == pytest.approx(TC / 2, abs=DT)     # int e^2 dt = T/2
    assert out['itae_deg_s2'][0] == pytest.approx(TC ** 2, abs=DT)   # int t e dt = T^2
    assert metrics.integral_errors(T, -e, DT)['iae_deg_s'][0] == pytest.approx(TC, abs=DT)


def test_rms_of_constant_ramp_and_sine():
    assert metrics.rms(np.full(100, -3.0))[0] == pytest.approx(3.0)
    ramp = np.linspace(0.0, 1.0, 100001)
    assert metrics.rms(ramp)[0] == pytest.approx(1 / math.sqrt(3), rel=1e-4)
    sine = 2.0 * np.sin(2 * np.pi * np.arange(1000) / 100)
    assert metrics.rms(sine)[0] == pytest.approx(2.0 / math.sqrt(2), rel=1e-9)


def test_total_variation():
    zigzag = np.array([0.0, 1.0, -1.0, 1.0, -1.0])            # 1 + 2 + 2 + 2
    assert metrics.total_variation(zigzag)[0] == pytest.approx(7.0)
    sine = 3.0 * np.sin(2 * np.pi * np.arange(0, 4001) / 1000)  # 4 periods: 4 * 4A
    assert metrics.total_variation(sine)[0] == pytest.approx(48.0, rel=1e-5)
    assert metrics.total_variation(np.linspace(0, 5, 50))[0] == pytest.approx(5.0)


def test_reaching_step_and_band():
    s = np.array([[3.0, 2.0, 1.0, -0.5, 0.4, -0.3, 0.2],
                  [1.0, 0.9, 0.8, 0.7, 0.6, 0.5, 0.4]])
    np.testing.assert_array_equal(metrics.reaching_step(s)[:1], [3.0])
    assert np.isnan(metrics.reaching_step(s)[1])
    band = metrics.sliding_band(s)
    assert band[0] == pytest.approx(0.5)
    assert np.isnan(band[1])


def test_evaluate_batch_and_success():
    tau = 0.2
    t = np.arange(300) * tau
    good = 10 * (1 - np.exp(-t / 1.0))                  # settles at 3.9 s
    offset = 10 * (1 - np.exp(-t / 1.0)) - 0.75         # Gao DSMC under 0.5 deg disturbance
    diverged = 10 * np.exp(t / 5.0)
    phi = np.vstack([good, offset, diverged])
    dD = np.vstack([np.ones(300), np.zeros(300), np.ones(300)])
    demanded = dD.copy()
    demanded[0, :30] = 2.0                               # 10 % saturated
    out = evaluate(t, phi, np.full(300, 10.0), dD, demanded, tau, spec=Spec())
    assert out['settling_time_s'][0] == pytest.approx(4.0)      # first sample >= ln 50
    assert out['settling_time_s'][1] == math.inf
    assert out['steady_error_deg'][1] == pytest.approx(0.75, abs=1e-9)
    assert out['saturated_fraction'][0] == pytest.approx(0.1)
    assert out['control_effort_deg2_s'][0] == pytest.approx(300 * tau)
    assert out['max_abs_dD_deg'][2] == 1.0
    assert list(out['bounded']) == [True, True, False]
    assert list(out['success']) == [True, False, False]
    assert np.all(np.isnan(out['reaching_step']))
    assert set(metrics.METRICS) <= set(out)


def test_spec_refuses_nonsense():
    with pytest.raises(ValueError, match='settling_time_s'):
        Spec(settling_time_s=-1.0)

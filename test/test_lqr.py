"""Integral LQR baseline: gain, closed loop, disturbance rejection, anti-windup."""

import json

import numpy as np
from p15035_autopilot.cli.main import main
from p15035_autopilot.control.autopilot import AutopilotConfig, LateralAutopilot
from p15035_autopilot.laws.law import LawStepper
from p15035_autopilot.laws.lqr import lqr_gain, LQRIntegral, LQRParams
from p15035_autopilot.model.plant import printed_model
from p15035_autopilot.model.references import Reference
from p15035_autopilot.sim.simulation import PlantOptions, simulate
import pytest

STEP = Reference('step', 10.0)


def test_gain_matches_python_control_dlqr():
    control = pytest.importorskip('control', reason='python-control cross-check')
    m = printed_model()
    K = lqr_gain(m.A, m.b, m.C, 0.2, LQRParams(lqr_q_roll=2.0, lqr_q_int=0.05,
                                               lqr_q_state=1e-4, lqr_r_input=0.5))
    n = 4
    Aa = np.block([[m.A, np.zeros((n, 1))], [0.2 * m.C[:1], np.ones((1, 1))]])
    Ba = np.concatenate([m.b, [0.0]])[:, None]
    Q = np.zeros((n + 1, n + 1))
    Q[:n, :n] = 2.0 * np.outer(m.C[0], m.C[0]) + 1e-4 * np.eye(n)
    Q[n, n] = 0.05
    K_ref, _, _ = control.dlqr(Aa, Ba, Q, np.array([[0.5]]))
    np.testing.assert_allclose(K, np.asarray(K_ref).reshape(-1), rtol=1e-6)


def test_closed_loop_is_stable():
    m = printed_model()
    law = LQRIntegral(m.A, m.b, m.C, 0.2)
    assert np.max(np.abs(law.closed_loop_poles())) < 1.0


def test_step_and_disturbance_rejection():
    r = simulate(AutopilotConfig.of(law='lqr', estimator='true'), steps=2000, reference=STEP,
                 plant=PlantOptions(disturbance_deg=0.5))
    assert abs(r.phi[-1] - 10.0) < 0.01
    nominal = simulate(AutopilotConfig.of(law='lqr'), steps=300, reference=STEP)
    assert np.max(nominal.phi) < 11.0                  # overshoot <= 10 % (tuning constraint)
    assert abs(nominal.phi[-1] - 10.0) < 0.05


def test_integral_frozen_in_the_saturated_direction():
    m = printed_model()
    law = LawStepper(LQRIntegral(m.A, m.b, m.C, 0.2))
    x = np.zeros(4)
    u = law.command(x, 10.0)                 # roll below the command: u > 0, xi decreasing
    law.applied(u - 1.0)                     # clamped: would push u further up
    assert law.state['xi'] == 0.0
    law.applied(law.command(x, 10.0))        # not saturated: integrates
    assert law.state['xi'] == pytest.approx(0.2 * -10.0)


def test_refuses_bad_weights():
    with pytest.raises(ValueError, match='q_roll'):
        LateralAutopilot(AutopilotConfig.of(law='lqr', lqr_q_roll=0.0))


def test_cli_simulate_lqr(capsys):
    assert main(['simulate', '--law', 'lqr', '--json']) == 0
    out = json.loads(capsys.readouterr().out)
    assert out['law'] == 'lqr'
    assert abs(out['phi_final_deg']) < 0.05
    assert out['qsm_band_measured'] is None

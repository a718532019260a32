"""PID roll baseline: structure, anti-windup, rate estimate, tuned behaviour."""

import json

import numpy as np
from p15035_autopilot.cli.main import main
from p15035_autopilot.control.autopilot import AutopilotConfig, LateralAutopilot
from p15035_autopilot.laws.law import LawStepper
from p15035_autopilot.laws.pid import PIDParams, PIDRoll
from p15035_autopilot.model.plant import printed_model
from p15035_autopilot.model.references import Reference
from p15035_autopilot.sim.metrics import evaluate
from p15035_autopilot.sim.simulation import PlantOptions, simulate
import pytest

STEP = Reference('step', 10.0)


def _metrics(result):
    m = evaluate(result.t, result.phi, result.roll_command, result.dD, result.dD_demanded, 0.2)
    return {k: float(v[0]) for k, v in m.items()}


def test_nominal_step_meets_the_tuning_constraints():
    m = _metrics(simulate(AutopilotConfig.of(law='pid'), steps=300, reference=STEP))
    assert m['overshoot_pct'] <= 10.0
    assert m['settling_time_s'] <= 5.0
    assert m['max_abs_dD_deg'] <= 10.0
    assert m['steady_error_deg'] < 1e-6


def test_integral_action_removes_a_constant_matched_disturbance():
    r = simulate(AutopilotConfig.of(law='pid', estimator='true'), steps=400, reference=STEP,
                 plant=PlantOptions(disturbance_deg=0.5))
    assert abs(r.phi[-1] - 10.0) < 1e-3
    # The integrator holds the trim input minus the disturbance.
    assert r.dD[-1] == pytest.approx(10.0 / 170.0 - 0.5, abs=1e-3)


def test_roll_rate_is_the_backward_difference_of_roll():
    """p(k) read from x(k) alone equals (phi(k) - phi(k-1)) / tau on the true state."""
    r = simulate(AutopilotConfig.of(law='pid', estimator='true'), steps=60, reference=STEP,
                 x0=(1.0, 0.3, -0.2, 0.1), plant=PlantOptions(disturbance_deg=0.2))
    m = printed_model()
    law = LawStepper(PIDRoll(m.A, m.b, m.C, 0.2))
    rate = law.law.rows.index('rate')
    for k in range(1, 60):
        law.memory = (0.0, r.dD[k - 1], 0.0, 0.0, 1.0)      # u(k-1) is what the rate needs
        law.command(r.x[k], 10.0)
        assert law.lin[rate] == pytest.approx((r.phi[k] - r.phi[k - 1]) / 0.2, abs=1e-9)


def _lag_model(pole: float, num_phi):
    from p15035_autopilot.model.plant import shift_register
    den = np.poly([0.95, 0.6, 0.5, pole])
    num = np.array([num_phi, [0.0, -0.02, 0.03, 0.0, 0.0]])
    return shift_register(num, den, 'lag', 0.2)


@pytest.mark.parametrize('pole', [1e-9, 0.0])
def test_rate_row_is_finite_for_a_pole_at_or_near_zero(pole):
    """A pole at (or 1e-9 from) z = 0: A is (nearly) singular, the rate is still exact."""
    model = _lag_model(pole, [0.0, 0.2, -0.19, 0.0, 0.0])
    assert abs(np.linalg.det(model.A)) < 1e-8
    law = LawStepper(PIDRoll(model.A, model.b, model.C, 0.2))
    rate = law.law.rows.index('rate')
    assert np.all(np.isfinite(law.law.rows.matrix))
    assert np.max(np.abs(law.law.rows.matrix)) < 100.0
    x, phi_prev = np.array([0.3, -0.1, 0.2, 0.05]), None
    for k in range(40):
        u = law.command(x, 5.0)
        phi = float(model.C[0] @ x)
        if phi_prev is not None:
            assert law.lin[rate] == pytest.approx((phi - phi_prev) / 0.2, abs=1e-9)
        law.applied(u)
        phi_prev = phi
        x = model.A @ x + model.b * u


def test_a_model_whose_previous_roll_is_not_in_the_state_is_refused():
    """Pole at 0 and roll reading the oldest shifted sample: phi(k-1) is not in x(k)."""
    model = _lag_model(0.0, [0.0, 0.2, -0.19, 0.05, 0.01])
    with pytest.raises(ValueError, match='previous roll is not determined'):
        PIDRoll(model.A, model.b, model.C, 0.2)


def test_no_integration_in_the_saturated_direction():
    m = printed_model()
    law = LawStepper(PIDRoll(m.A, m.b, m.C, 0.2, PIDParams(pid_ki=1.0)))
    x = np.zeros(4)
    u = law.command(x, 10.0)                    # large positive demand
    law.applied(min(u, 0.5))                    # clamped high
    i_before = law.state['integrator']
    assert i_before > 0
    law.command(x, 10.0)                        # still pushing up: frozen
    law.applied(0.5)
    assert law.state['integrator'] == i_before
    law.applied(law.command(x, -10.0))          # pushing down: integrates again
    assert law.state['integrator'] < i_before


def test_integrator_is_clamped():
    m = printed_model()
    law = LawStepper(PIDRoll(m.A, m.b, m.C, 0.2,
                             PIDParams(pid_ki=10.0, pid_integrator_limit_deg=2.0)))
    x = np.zeros(4)
    for _ in range(50):
        law.applied(law.command(x, 30.0))
    assert law.state['integrator'] == pytest.approx(2.0)


def test_saturation_does_not_wind_up():
    """With a tight limit the overshoot stays small thanks to the frozen integrator."""
    r = simulate(AutopilotConfig.of(law='pid', elevon_limit_deg=1.0), steps=300, reference=STEP)
    m = _metrics(r)
    assert m['saturated_fraction'] > 0.01
    assert m['overshoot_pct'] < 10.0
    assert m['steady_error_deg'] < 1e-3


@pytest.mark.parametrize('field,value', [('pid_kp_s', -1.0), ('pid_time_constant_s', 0.0),
                                         ('pid_integrator_limit_deg', -1.0)])
def test_refuses_bad_gains(field, value):
    with pytest.raises(ValueError, match=field.removeprefix('pid_')):
        LateralAutopilot(AutopilotConfig.of(law='pid', **{field: value}))


def test_cli_simulate_pid(capsys):
    assert main(['simulate', '--law', 'pid', '--json']) == 0
    out = json.loads(capsys.readouterr().out)
    assert out['law'] == 'pid'
    assert abs(out['phi_final_deg']) < 0.01          # regulated from x0 = (10, 0, 0, 0)
    assert out['qsm_band_theory'] is None and out['reaching_step'] is None
    assert main(['simulate', '--law', 'pid', '--reference', 'step:10', '--json']) == 0
    out = json.loads(capsys.readouterr().out)
    assert out['phi_final_deg'] == pytest.approx(10.0, abs=0.01)

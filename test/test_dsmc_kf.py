"""dsmc-kf: Gao's DSMC with the Kalman filter's disturbance estimate and a boundary layer."""

import numpy as np
from p15035_autopilot.autopilot import AutopilotConfig, LateralAutopilot
from p15035_autopilot.law import LawStepper
from p15035_autopilot.references import Reference
from p15035_autopilot.simulation import PlantOptions, simulate
import pytest

STEP = Reference('step', 10.0)


def test_without_an_estimate_and_layer_it_is_gaos_dsmc():
    """Estimator 'true' has no disturbance estimate; boundary layer 0 keeps sgn(s)."""
    a = simulate(AutopilotConfig(law='dsmc', estimator='true'), steps=150, reference=STEP)
    b = simulate(AutopilotConfig(law='dsmc-kf', estimator='true'), steps=150, reference=STEP)
    np.testing.assert_array_equal(a.dD, b.dD)


def test_kalman_estimate_removes_the_disturbance_offset():
    plant = PlantOptions(disturbance_deg=0.5)
    gao = simulate(AutopilotConfig(law='dsmc'), steps=300, reference=STEP, plant=plant)
    kf = simulate(AutopilotConfig(law='dsmc-kf'), steps=300, reference=STEP, plant=plant)
    assert abs(gao.phi[-30:].mean() - 10.0) > 0.5            # Gao: ~0.75 deg offset
    assert abs(kf.phi[-30:].mean() - 10.0) < 0.01
    ap = LateralAutopilot(AutopilotConfig(law='dsmc-kf'))
    y = np.zeros(2)
    for _ in range(3):
        ap.step(y, 0.0)
    assert ap.law.reads_disturbance


def test_boundary_layer_makes_the_switching_term_linear_inside():
    config = AutopilotConfig(law='dsmc-kf', boundary_layer=2.0)
    law = LateralAutopilot(config).law
    stepper = LawStepper(law)
    x = np.zeros(4)
    x[0] = 0.5                                        # s = c^T x = 0.5 (c0 = 1), inside
    u_in = stepper.command(x, 0.0, d_hat=0.0)
    u_lin = stepper.lin[3]
    assert u_in == pytest.approx(u_lin - law.switching_gain * 0.25)
    assert stepper.command(x, 0.0, d_hat=0.3) == pytest.approx(u_in - 0.3)
    x[0] = 50.0                                       # far outside: full switching term
    stepper.command(x, 0.0)
    assert stepper.command(x, 0.0) == pytest.approx(stepper.lin[3] - law.switching_gain)


def test_bad_boundary_layer_is_refused():
    with pytest.raises(ValueError, match='boundary_layer >= 0'):
        LateralAutopilot(AutopilotConfig(law='dsmc-kf', boundary_layer=-1.0))

"""Model-reference SMC: matched reference model, Theorem 1, laws (34)-(35)."""

import numpy as np
from p15035_autopilot.control.autopilot import AutopilotConfig, LateralAutopilot
from p15035_autopilot.laws.law import LawStepper
from p15035_autopilot.laws.mrsmc import (design_reference_model, matching_gains, MatchingError,
                                         MRSMC)
from p15035_autopilot.model.references import Reference
from p15035_autopilot.model.surface import place_surface
from p15035_autopilot.sim.simulation import PlantOptions, simulate
import pytest

POLES = (0.9044, 0.6, 0.6, 0.6)
SQUARE = Reference('square', 10.0, 20.0)


def test_reference_model_is_matched_with_unit_roll_gain(printed):
    rm = design_reference_model(printed.A, printed.b, printed.C, (0.8, 0.7, 0.6, 0.5))
    dAG, dH = matching_gains(printed.A, printed.b, rm.G, rm.H)
    # with b = e1 a matched G differs from A only in its first row
    np.testing.assert_array_equal(rm.G[1:], printed.A[1:])
    np.testing.assert_allclose(np.sort(np.linalg.eigvals(rm.G).real), [0.5, 0.6, 0.7, 0.8],
                               atol=1e-9)
    assert rm.dc_gains()[0] == pytest.approx(1.0, abs=1e-12)
    # same zeros as the plant: psi/phi steady ratio is the plant's 0.014/0.017
    assert rm.dc_gains()[1] == pytest.approx(0.014 / 0.017, abs=1e-12)
    np.testing.assert_allclose(rm.H, printed.b * dH)


def test_unmatched_models_refused_with_the_failed_condition(printed):
    rm = design_reference_model(printed.A, printed.b, printed.C, POLES)
    G = rm.G.copy()
    G[2, 0] += 0.1
    with pytest.raises(MatchingError, match='A - G = b\\*dAG'):
        matching_gains(printed.A, printed.b, G, rm.H)
    with pytest.raises(MatchingError, match='H = b\\*dH'):
        matching_gains(printed.A, printed.b, rm.G, rm.H + np.array([0, 1.0, 0, 0]))
    G = printed.A.copy()
    G[0] = [2.2, -1.21, 0, 0]   # poles 1.1, 1.1: matched but unstable
    with pytest.raises(MatchingError, match='unstable'):
        matching_gains(printed.A, printed.b, G, rm.H)
    with pytest.raises(MatchingError, match='unit circle'):
        design_reference_model(printed.A, printed.b, printed.C, (1.05, 0.6, 0.6, 0.6))
    c = place_surface(printed.A, printed.b, (0.5, 0.5, 0.5))
    with pytest.raises(ValueError, match='0 < phi_r < 1'):
        MRSMC(printed.A, printed.b, c, rm, phi_r=1.0)


@pytest.mark.parametrize('estimator', ['true', 'kalman', 'reconstruct'])
def test_tracking_error_is_zero_once_sigma_is_zero(estimator):
    r = simulate(AutopilotConfig.of(law='mrsmc', estimator=estimator), steps=300, reference=SQUARE)
    assert np.max(np.abs(r.phi - r.phi_ref)) <= 1e-9
    assert np.max(np.abs(r.psi - r.psi_ref)) <= 1e-9
    # and the reference model really follows the square wave
    assert r.phi_ref[49] == pytest.approx(10.0, abs=0.01)
    assert r.phi_ref[99] == pytest.approx(-10.0, abs=0.01)


def test_linear_reaching_law_from_a_nonzero_error(printed):
    c = place_surface(printed.A, printed.b, (0.5, 0.5, 0.5))
    rm = design_reference_model(printed.A, printed.b, printed.C, POLES)
    law = LawStepper(MRSMC(printed.A, printed.b, c, rm, phi_r=0.7))
    x = np.array([5.0, 4.0, 3.0, 2.0])
    law.memory = (0.0,) * 4        # w starts at 0, the plant elsewhere
    sig = []
    for k in range(40):
        u = law.command(x, 10.0)
        law.applied(u)
        sig.append(law.sigma)
        x = printed.step(x, u)
    sig = np.array(sig)
    np.testing.assert_allclose(sig[1:], 0.7 * sig[:-1], atol=1e-9)
    assert abs(sig[0]) > 0.5


def test_noisy_tracking_is_bounded():
    cfg = AutopilotConfig.of(law='mrsmc', estimator='kalman')
    r = simulate(cfg, steps=300, reference=SQUARE, plant=PlantOptions(noise_deg=0.05, seed=3))
    err = r.phi - r.phi_ref
    assert np.sqrt(np.mean(err ** 2)) < 0.5
    assert LateralAutopilot(cfg).law.phi_r == 0.5

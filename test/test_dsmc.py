"""Gao's reaching law, the DSMC (19) and the disturbance-estimating DSMC."""

import numpy as np
from p15035_autopilot.control.autopilot import AutopilotConfig
from p15035_autopilot.laws.dsmc import (DisturbanceEstimatingDSMC, DSMC, GaoReachingLaw,
                                        ReachingLawError)
from p15035_autopilot.laws.law import LawStepper
from p15035_autopilot.model.references import Reference
from p15035_autopilot.model.surface import place_surface
from p15035_autopilot.sim.simulation import PlantOptions, reaching_step, simulate
import pytest

NOMINAL = AutopilotConfig.of(law='dsmc', estimator='true')
X0 = (10.0, 0.0, 0.0, 0.0)


def test_band_formulas_for_the_papers_values():
    g = GaoReachingLaw()
    assert (g.q, g.eps, g.tau_s) == (0.4, 0.3, 0.2)
    assert round(g.band_theory, 4) == 0.1304
    assert g.band_invariant == pytest.approx(0.06)
    assert g.cycle_amplitude == pytest.approx(0.03125)


@pytest.mark.parametrize('kwargs, failed', [
    ({'eps': 0.0}, 'eps > 0'),
    ({'eps': -0.3}, 'eps > 0'),
    ({'q_per_s': -0.4}, 'q\\*tau > 0'),
    ({'q_per_s': 5.0}, '1 - q\\*tau > 0'),
    ({'q_per_s': 6.0}, '1 - q\\*tau > 0'),
    ({'tau_s': 0.0}, 'tau > 0'),
])
def test_reaching_law_refusals_name_the_condition(kwargs, failed):
    with pytest.raises(ReachingLawError, match=failed):
        GaoReachingLaw(**kwargs)


def test_closed_loop_surface_obeys_the_reaching_law_exactly():
    r = simulate(NOMINAL, steps=120, x0=X0)
    g = GaoReachingLaw()
    s = r.s
    np.testing.assert_allclose(s[1:] - s[:-1], [g.increment(v) for v in s[:-1]], atol=1e-9)


def test_qsm_attributes_band_and_two_cycle():
    r = simulate(NOMINAL, steps=400, x0=X0)
    g = GaoReachingLaw()
    s = r.s
    k = reaching_step(s)
    assert k is not None and k > 1
    # (a) monotone approach before the first crossing
    assert np.all(np.diff(np.abs(s[:k])) < 0)
    # (b) a sign change at every sample after the first crossing
    assert np.all(np.sign(s[k:-1]) != np.sign(s[k + 1:]))
    # (c) inside eps*tau (and so inside Gao's band) from then on
    assert np.max(np.abs(s[k:])) <= g.band_invariant + 1e-12
    assert np.max(np.abs(s[k:])) <= g.band_theory / 2
    # the settled 2-cycle: peak to peak 2 eps tau / (2 - q tau) = 0.0625
    tail = s[-100:]
    assert np.ptp(tail) == pytest.approx(2 * g.cycle_amplitude, abs=1e-9)
    assert 2 * g.cycle_amplitude == pytest.approx(0.0625)


def test_dsmc_roll_setpoint_is_reached():
    r = simulate(NOMINAL, steps=300, reference=Reference('step', 5.0))
    assert abs(r.phi[-1] - 5.0) < 0.01
    # psi goes where the single input puts it: the DC-gain ratio 140/170
    assert r.psi[-1] == pytest.approx(5.0 * 140 / 170, abs=0.01)


def test_constant_matched_disturbance_leaves_the_predicted_offset(printed):
    d = 0.5
    g = GaoReachingLaw()
    r = simulate(NOMINAL, steps=600, x0=X0, plant=PlantOptions(disturbance_deg=d))
    s_ss = (d - g.eps * g.tau_s) / (g.q * g.tau_s)
    assert r.s[-1] == pytest.approx(s_ss, abs=1e-6)
    c = place_surface(printed.A, printed.b, (0.5, 0.5, 0.5))
    v_ss = s_ss / c.sum()  # shift register: all states equal in steady state
    phi_ss = printed.C[0].sum() * v_ss
    assert phi_ss == pytest.approx(0.748, abs=1e-3)
    assert r.phi[-1] == pytest.approx(phi_ss, abs=1e-6)


@pytest.mark.parametrize('estimator', ['true', 'kalman', 'reconstruct'])
def test_dsmc_de_removes_the_offset(estimator):
    cfg = AutopilotConfig.of(law='dsmc-de', estimator=estimator)
    r = simulate(cfg, steps=400, x0=X0, plant=PlantOptions(disturbance_deg=0.5))
    assert abs(r.phi[-1]) < 0.01
    assert np.max(np.abs(r.phi[-100:])) < 0.01


def test_dsmc_de_estimate_converges_and_filter_is_validated(printed):
    c = place_surface(printed.A, printed.b, (0.5, 0.5, 0.5))
    law = LawStepper(DisturbanceEstimatingDSMC(printed.A, printed.b, printed.C, c,
                                               GaoReachingLaw(), filter_pole=0.5))
    x = np.array([3.0, 0, 0, 0])
    for _ in range(80):
        u = law.command(x)
        law.applied(u)
        x = printed.step(x, u + 0.5)
    assert law.state['d_hat'] == pytest.approx(0.5, abs=1e-9)
    with pytest.raises(ValueError, match='de_filter_pole'):
        DisturbanceEstimatingDSMC(printed.A, printed.b, printed.C, c, GaoReachingLaw(),
                                  filter_pole=1.0)


def test_sinusoidal_disturbance_rejected_better_by_dsmc_de():
    plant = PlantOptions(disturbance_sine_deg=0.5, disturbance_period_s=10.0)
    rms = {}
    for law in ('dsmc', 'dsmc-de'):
        r = simulate(AutopilotConfig.of(law=law, estimator='true'), steps=400, plant=plant)
        rms[law] = np.sqrt(np.mean(r.phi[100:] ** 2))
    assert rms['dsmc-de'] < 0.5 * rms['dsmc']


def test_dsmc_refuses_cb_zero(printed):
    with pytest.raises(ValueError, match='c\\^T b = 0'):
        DSMC(printed.A, printed.b, printed.C, np.array([0.0, 1, 0, 0]), GaoReachingLaw())

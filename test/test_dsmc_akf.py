"""dsmc-akf: dsmc-kf on a Kalman filter whose disturbance gain follows its innovations.

batch = simulate to 1e-9 for this law on every disturbance profile and fault is
test_disturbances.py's (parametrised over every registered law).
"""

import numpy as np
from p15035_autopilot.control.autopilot import AutopilotConfig, LateralAutopilot
from p15035_autopilot.control.estimators import SteadyStateKalman
from p15035_autopilot.laws.kalman_gain import kalman_design
from p15035_autopilot.model.disturbances import Profile
from p15035_autopilot.model.plant import get_model
from p15035_autopilot.model.references import Reference
from p15035_autopilot.sim.batch import BatchPlant, simulate_batch
from p15035_autopilot.sim.simulation import PlantOptions, simulate
import pytest

STEP = Reference('step', 10.0)
KF = {'q_per_s': 3.0, 'eps': 1.0, 'sliding_poles': [0.8, 0.85, 0.85], 'boundary_layer': 0.8,
      'disturbance_var_deg2': 0.03, 'process_var_deg2': 0.01}
PLANTS = [PlantOptions(disturbance_deg=0.4, noise_deg=0.2, gain_scale=0.8, seed=1),
          PlantOptions(disturbances=(Profile('sine', size_deg=0.3, period_s=8.0),),
                       noise_deg=0.2, pole_scale=1.1, seed=2),
          PlantOptions(noise_deg=0.3, measurement_delay_s=0.2, seed=3)]


def _config(**changes):
    return AutopilotConfig.of(law='dsmc-akf', **{**KF, **changes})


@pytest.mark.parametrize('plant', PLANTS)
def test_authority_zero_is_dsmc_kf_exactly(plant):
    a = simulate(AutopilotConfig.of(law='dsmc-kf', **KF), steps=200, reference=STEP,
                 plant=plant)
    b = simulate(_config(adapt_authority=0.0), steps=200, reference=STEP, plant=plant)
    np.testing.assert_array_equal(b.dD, a.dD)
    np.testing.assert_array_equal(b.s, a.s)


@pytest.mark.parametrize('plant', PLANTS)
def test_at_a_frozen_schedule_the_own_filter_is_the_estimators(plant):
    """A vanishing rate keeps the table at its centre: dsmc-kf to rounding.

    The recovered innovation then runs the configured filter again (a second copy of the
    same recursion, so equal to rounding, not bit for bit).
    """
    a = simulate(AutopilotConfig.of(law='dsmc-kf', **KF), steps=200, reference=STEP,
                 plant=plant)
    b = simulate(_config(adapt_authority=1e-14), steps=200, reference=STEP, plant=plant)
    assert np.max(np.abs(b.dD - a.dD)) < 1e-9


def test_the_innovation_is_recovered_from_the_estimate_with_a_rate_state():
    """A hidden disturbance-rate state: the law's copy carries it and recovers y(k).

    With a rate state the estimator hands out x_hat and d_hat only.
    """
    cfg = _config(adapt_authority=1e-14, disturbance_rate_var_deg2=1e-5)
    ap = LateralAutopilot(cfg)
    assert ap.estimator.size == 6
    law = ap.law
    rng = np.random.default_rng(4)
    est = SteadyStateKalman(get_model('printed'), cfg.kalman)
    e, u = np.zeros(6), 0.0
    for k in range(40):
        y = rng.normal(scale=0.5, size=2) + [min(k, 10), 0.1 * k]
        out = ap.step(y, 10.0)
        e = est.linear(e, u, y, None)
        u = out.command.dD_deg
        mem = ap.law_memory
        np.testing.assert_allclose([mem[f'e_base{i}'] for i in range(6)], e, atol=1e-9)
        np.testing.assert_allclose([mem[f'e_own{i}'] for i in range(6)], e, atol=1e-9)
    assert law.points == 9


def test_the_gain_table_spans_the_declared_decades_around_the_configured_variance():
    law = LateralAutopilot(_config(adapt_span_dec=1.0)).law
    model = get_model('printed')
    assert law.points == 5
    for j, scale in enumerate([0.1, 10 ** -0.5, 1.0, 10 ** 0.5, 10.0]):
        want = kalman_design(model, 0.01, 0.04, 0.03 * scale).gain
        np.testing.assert_allclose(law.table[j], want, rtol=1e-12)
    # more disturbance variance, more gain on the disturbance state
    assert np.all(np.diff(np.abs(law.table[:, 4, 0])) > 0)


def _schedule(config, plant, steps=300):
    """Return the table position t(k) and the ratio z(k) of one run (single-run controller)."""
    ap = LateralAutopilot(config)
    sim = plant.build(None, config.tau_s)
    sim.disturbance_deg = plant.matched_sequence(steps, config.tau_s).__getitem__
    noise = plant.noise_sequence(steps)
    t, z = [], []
    for k in range(steps):
        y = sim.true_output() + (noise[k] if noise is not None else 0.0)
        sim.advance(ap.step(y, 10.0).command.dD_deg)
        mem = ap.law_memory
        t.append(mem['t'])
        z.append(mem['d_var'] / mem['noise_var'])
    return np.array(t), np.array(z)


def test_white_noise_only_reads_as_noise_and_slows_the_disturbance_state():
    """No disturbance, the design model, white noise: z stays near 1 (its noise-only value).

    Below z_h = 1.5 the schedule sits on the slow side of the configured Q_d.
    """
    t, z = _schedule(_config(adapt_authority=1.0, adapt_snr_half=1.5),
                     PlantOptions(noise_deg=0.2, seed=7))
    assert 0.5 < np.median(z[100:]) < 1.5
    assert np.median(t[150:]) < 3.5 and t[-1] < 4.0


def test_a_disturbance_that_moves_raises_the_disturbance_state():
    """A 0.5 deg sine of 6 s period on 0.1 deg noise: d_hat varies far beyond its noise."""
    t, z = _schedule(_config(adapt_authority=1.0, adapt_snr_half=1.5),
                     PlantOptions(disturbances=(Profile('sine', size_deg=0.5, period_s=6.0),),
                                  noise_deg=0.1, seed=7))
    assert np.median(z[100:]) > 5.0
    assert np.all(t[100:] > 4.0 + 1.0)


def test_batch_runs_the_schedule_like_simulate():
    cfg = _config(adapt_authority=1.0, adapt_window_s=3.0, adapt_snr_half=1.2)
    plant = BatchPlant.from_options(PLANTS[:2], steps=150, tau_s=0.2)
    res = simulate_batch(cfg, plant, steps=150, reference=STEP)
    for i, p in enumerate(PLANTS[:2]):
        one = simulate(cfg, steps=150, reference=STEP, plant=p)
        assert np.max(np.abs(res.dD[i] - one.dD)) < 1e-9


@pytest.mark.parametrize('changes', [{'estimator': 'reconstruct'},
                                     {'disturbance_var_deg2': 0.0}])
def test_without_the_kalman_disturbance_state_it_is_dsmc_kf(changes):
    plant = PLANTS[1]
    a = simulate(AutopilotConfig.of(law='dsmc-kf', **{**KF, **changes}), steps=100,
                 reference=STEP, plant=plant)
    b = simulate(_config(adapt_authority=1.0, **changes), steps=100, reference=STEP, plant=plant)
    np.testing.assert_array_equal(b.dD, a.dD)
    assert not LateralAutopilot(_config(adapt_authority=1.0, **changes)).law.adapting


def test_the_one_run_path_sums_the_same_bits_as_the_all_runs_path():
    """The controller step blends the two table points around t; rows blend all M."""
    from types import SimpleNamespace
    from p15035_autopilot.laws.law import FLOAT_OPS
    generic = SimpleNamespace(**vars(FLOAT_OPS))          # same helpers, not FLOAT_OPS
    cfg = _config(adapt_authority=1.0, adapt_snr_half=1.2, adapt_window_s=2.0)
    a, b = LateralAutopilot(cfg), LateralAutopilot(cfg)
    law = b.law
    b._control = lambda lin, memory, r, ops: law.control(lin, memory, r, generic)
    rng = np.random.default_rng(9)
    ts = set()
    for k in range(120):
        y = rng.normal(scale=0.3, size=2) + [10.0 * (k > 5) + np.sin(k / 5), 0.0]
        ca, cb = a.step(y, 10.0).command, b.step(y, 10.0).command
        assert ca.dD_deg == cb.dD_deg
        assert a.law_memory == b.law_memory
        ts.add(round(a.law_memory['t'], 1))
    assert len(ts) > 5                                   # the schedule moved

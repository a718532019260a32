"""The float fast path of LateralAutopilot.step agrees with the laws as they are written.

LateralAutopilot runs the rows derived from each law's and estimator's ``linear`` part,
fused into one matrix product per sample, then the law's own ``control`` and ``advance``
on floats. Here the same controller runs through the reference forms
(:class:`~p15035_autopilot.laws.law.LawStepper`,
:class:`~p15035_autopilot.laws.law.EstimatorStepper`:
``linear`` evaluated in numpy every sample, as the paper's equations read), and both run the
same long closed loops: every law x every estimator, mismatched plants, disturbance, output
noise and active surface limits. Every signal must agree to 1e-12 relative to its size (see
FROM_STATES for the few measured against the size of the states they are formed from).
"""

import math

import numpy as np
from p15035_autopilot.control.autopilot import AutopilotConfig, LateralAutopilot, LAWS
from p15035_autopilot.control.mixer import ElevonCommand, ElevonMixer
from p15035_autopilot.laws.law import EstimatorStepper, LawStepper
from p15035_autopilot.model.references import Reference
from p15035_autopilot.sim.simulation import PlantOptions
import pytest

RTOL = 1e-12
STEPS = 1500


# --- the reference: each law's and estimator's own readable form -------------------------

def reference_step(est, law, lim, trim, y, r, x_true):
    """One step of the reference controller: (left, right, demanded, sigma, x_hat, ref)."""
    x_hat = est.update(y, x_true)
    demanded = float(law.command(x_hat, r, est.disturbance_estimate))
    left = min(max(trim + 0.5 * demanded, -lim), lim)
    right = min(max(trim - 0.5 * demanded, -lim), lim)
    law.applied(left - right)
    est.predict(left - right)
    return left, right, demanded, float(law.sigma), x_hat, np.array(law.reference_outputs)


# --- the comparison -----------------------------------------------------------------------

def _run_both(config, plant_options, steps=STEPS, x0=(2.0, 1.0, 0.0, -1.0)):
    """Close the loop with the fast path; feed the reference the same measurements."""
    fast = LateralAutopilot(config)
    est = EstimatorStepper(fast.estimator)
    law = LawStepper(fast.law)
    lim, trim = fast.mixer.limit_deg, fast.mixer.trim_deg
    sim = plant_options.build(x0, config.tau_s)
    ref = Reference('square', 10.0, 24.0)
    names = ('left', 'right', 'demanded', 'sigma', 'x_hat', 'reference_outputs', 'd_est')
    a = {n: [] for n in names}
    b = {n: [] for n in names}
    extra_a, extra_b = [], []
    for k in range(steps):
        r = ref(k * config.tau_s)
        y = sim.measure()
        out = fast.step(y, r, x_true=sim.x)
        c = out.command
        for n, v in zip(names, (c.left_deg, c.right_deg, c.demanded_dD_deg, out.sigma,
                                out.x_hat, out.reference_outputs,
                                fast.disturbance_estimate)):
            a[n].append(v)
        for n, v in zip(names, reference_step(est, law, lim, trim, y, r, sim.x)
                        + (est.disturbance_estimate,)):
            b[n].append(v)
        extra_a.append(list(fast.law_memory.values()))
        extra_b.append(list(law.state.values()))
        sim.advance(c.dD_deg)
    if fast.law.memory_names:
        a['law_state'], b['law_state'] = extra_a, extra_b
    return ({n: np.asarray(v, dtype=float) for n, v in a.items()},
            {n: np.asarray(v, dtype=float) for n, v in b.items()})


# Small differences of state-sized terms (s = c^T (x - x_ss), S (x - w), the disturbance
# estimates): their rounding is that of the states (~600 here), so they are measured
# against the state size; every other signal against its own size.
FROM_STATES = ('sigma', 'd_est', 'law_state')


def _worst_relative(a, b):
    worst = {}
    state_size = float(np.max(np.abs(b['x_hat'])))
    for n in a:
        scale = max(1.0, float(np.max(np.abs(b[n]))))
        if n in FROM_STATES:
            scale = max(scale, state_size)
        worst[n] = float(np.max(np.abs(a[n] - b[n]))) / scale
    return worst


PLANTS = {
    'noise+disturbance': PlantOptions(gain_scale=1.3, pole_scale=0.8, disturbance_deg=0.5,
                                      disturbance_sine_deg=0.3, disturbance_period_s=9.0,
                                      noise_deg=0.2, seed=5),
    'nominal': PlantOptions(),
}


@pytest.mark.parametrize('plant', sorted(PLANTS))
@pytest.mark.parametrize('estimator', ['kalman', 'reconstruct', 'true'])
@pytest.mark.parametrize('law', sorted(LAWS))
def test_fast_path_matches_the_formulas(law, estimator, plant):
    config = AutopilotConfig.of(law=law, estimator=estimator, elevon_limit_deg=4.0, trim_deg=0.5)
    a, b = _run_both(config, PLANTS[plant])
    worst = _worst_relative(a, b)
    assert max(worst.values()) <= RTOL, worst
    # The limits were active, so the applied-dD feedback is exercised.
    saturated = np.abs((b['left'] - b['right']) - b['demanded']) > 1e-9
    assert saturated.mean() > 0.01


@pytest.mark.parametrize('law', sorted(LAWS))
def test_fast_path_matches_without_the_disturbance_state(law):
    config = AutopilotConfig.of(law=law, disturbance_var_deg2=0.0, elevon_limit_deg=6.0)
    a, b = _run_both(config, PLANTS['noise+disturbance'], steps=600)
    assert max(_worst_relative(a, b).values()) <= RTOL


@pytest.mark.parametrize('law', sorted(LAWS))
def test_reset_replays_the_same_run(law):
    config = AutopilotConfig.of(law=law, elevon_limit_deg=5.0)
    ys = np.random.default_rng(3).normal(0.0, 2.0, size=(80, 2))
    ap = LateralAutopilot(config)
    first = [ap.step(y, 5.0) for y in ys]
    ap.reset()
    again = [ap.step(y, 5.0) for y in ys]
    fresh = LateralAutopilot(config)
    new = [fresh.step(y, 5.0) for y in ys]
    for p, q, s in zip(first, again, new):
        assert p.command == q.command == s.command
        assert p.sigma == q.sigma == s.sigma
        np.testing.assert_array_equal(p.x_hat, q.x_hat)
        np.testing.assert_array_equal(p.reference_outputs, s.reference_outputs)


def test_step_result_and_command_types():
    ap = LateralAutopilot(AutopilotConfig.of(law='mrsmc', elevon_limit_deg=1.0))
    out = ap.step(np.array([3.0, -1.0]), 10.0)
    assert isinstance(out.x_hat, np.ndarray) and out.x_hat.shape == (4,)
    assert isinstance(out.reference_outputs, np.ndarray) and out.reference_outputs.shape == (2,)
    assert type(out.sigma) is float and type(out.command.dD_deg) is float
    assert out.command.saturated and abs(out.command.left_deg) <= 1.0
    with pytest.raises(AttributeError):
        out.command.left_deg = 0.0
    with pytest.raises(AttributeError):
        out.sigma = 0.0
    assert ElevonMixer(2.0).mix(1.0) == ElevonCommand(0.5, -0.5, 1.0)
    assert hash(ElevonMixer(2.0).mix(1.0)) == hash(ElevonCommand(0.5, -0.5, 1.0))
    assert 'left_deg=0.5' in repr(ElevonCommand(0.5, -0.5, 1.0))
    # The MR-SMC memory is the reference state w, by name.
    assert list(ap.law_memory) == ['w0', 'w1', 'w2', 'w3']


BAD_INPUTS = [
    ('y', np.array([math.nan, 0.0]), 'phi must be finite'),
    ('y', np.array([0.0, math.inf]), 'psi must be finite'),
    ('y', np.array([1.0, 2.0, 3.0]), r'must hold \[phi, psi\]'),
    ('y', 'x', r'must hold \[phi, psi\]'),
    ('y', [None, 1.0], 'phi must be a number'),
    ('r', math.nan, 'roll_ref_deg must be finite'),
    ('r', -math.inf, 'roll_ref_deg must be finite'),
    ('r', 'ten', 'roll_ref_deg must be a number'),
]


@pytest.mark.parametrize('estimator', ['kalman', 'reconstruct', 'true'])
@pytest.mark.parametrize('law', sorted(LAWS))
def test_a_refused_step_changes_nothing(law, estimator):
    """A refused call in the middle of a run: the run goes on as if it never happened."""
    config = AutopilotConfig.of(law=law, estimator=estimator, elevon_limit_deg=4.0)
    sim = PlantOptions(noise_deg=0.1, seed=2).build((2.0, 1.0, 0.0, -1.0), 0.2)
    ref = Reference('square', 10.0, 8.0)
    ys, xs = [], []
    twin, probe = LateralAutopilot(config), LateralAutopilot(config)
    outs_twin, outs_probe = [], []
    for k in range(120):
        y, x, r = sim.measure(), sim.x.copy(), ref(0.2 * k)
        if k in (0, 37, 61, 90):        # the first sample too: before any memory exists
            for what, bad, message in BAD_INPUTS:
                args = (bad, r) if what == 'y' else (y, bad)
                with pytest.raises(ValueError, match=message):
                    probe.step(*args, x_true=x)
            if estimator == 'true':
                with pytest.raises(ValueError, match='x_true'):
                    probe.step(y, r)
                with pytest.raises(ValueError, match='x_true'):
                    probe.step(y, r, x_true=np.full(4, math.nan))
            huge = np.array([1e308, 1e308])           # finite, but the estimate overflows
            with pytest.raises(FloatingPointError):
                if estimator == 'true':
                    probe.step(y, r, x_true=np.concatenate([huge, huge]))
                else:
                    probe.step(huge, r, x_true=x)
        outs_twin.append(twin.step(y, r, x_true=x))
        outs_probe.append(probe.step(y, r, x_true=x))
        sim.advance(outs_twin[-1].command.dD_deg)
        ys.append(y)
        xs.append(x)
    for p, q in zip(outs_twin, outs_probe):
        assert p.command == q.command and p.sigma == q.sigma
        np.testing.assert_array_equal(p.x_hat, q.x_hat)
    assert twin.law_memory == probe.law_memory
    assert twin.disturbance_estimate == probe.disturbance_estimate


# --- the batch simulator's special paths --------------------------------------------------

def _batch_vs_single(config, options, steps=150, x0=(1.0, 0.5, 0.0, 0.0)):
    from p15035_autopilot.sim.batch import RECORDED, BatchPlant, simulate_batch
    from p15035_autopilot.sim.simulation import simulate
    reference = Reference('square', 8.0, 10.0)
    plant = BatchPlant.from_options(options, steps=steps, tau_s=config.tau_s, x0=x0)
    batch = simulate_batch(config, plant, steps=steps, reference=reference,
                           record_states=True)
    worst = 0.0
    for i, o in enumerate(options):
        single = simulate(config, steps=steps, x0=x0, reference=reference, plant=o)
        pairs = [(getattr(single, n), batch.signals[n][i]) for n in RECORDED]
        pairs += [(single.x, batch.x[i]), (single.x_hat, batch.x_hat[i])]
        for a, b in pairs:
            worst = max(worst, np.max(np.abs(a - b)) / max(1.0, np.max(np.abs(a))))
    return worst


@pytest.mark.parametrize('law', sorted(LAWS))
def test_batch_with_trim_and_a_shared_plant(law):
    """Trim != 0 (the general mixer) and identical plants (the shared-plant product)."""
    config = AutopilotConfig.of(law=law, elevon_limit_deg=3.0, trim_deg=1.0)
    options = [PlantOptions(noise_deg=0.05, seed=s) for s in (1, 2, 3)]
    assert _batch_vs_single(config, options) < 1e-9
    config = AutopilotConfig.of(law=law, elevon_limit_deg=3.0)
    assert _batch_vs_single(config, [PlantOptions()] * 3) < 1e-9


def test_batch_plant_outside_companion_form():
    """A plant in other coordinates (x' = T x) takes the general update, same outputs."""
    from p15035_autopilot.sim.batch import BatchPlant, simulate_batch
    config = AutopilotConfig.of(law='dsmc', elevon_limit_deg=4.0)
    options = [PlantOptions(gain_scale=g, disturbance_deg=0.3, noise_deg=0.05, seed=s)
               for g, s in ((1.0, 1), (0.7, 2))]
    steps = 100
    plant = BatchPlant.from_options(options, steps=steps, tau_s=0.2, x0=(1.0, 0, 0, 0))
    T = np.eye(4) + 0.3 * np.random.default_rng(0).normal(size=(4, 4))
    Ti = np.linalg.inv(T)
    moved = BatchPlant(T @ plant.A @ Ti, plant.b @ T.T, plant.C @ Ti, plant.x0 @ T.T,
                       plant.disturbance_deg, plant.noise_deg)
    ref = Reference('step', 5.0)
    a = simulate_batch(config, plant, steps=steps, reference=ref)
    b = simulate_batch(config, moved, steps=steps, reference=ref)
    for name in ('phi', 'psi', 'dD', 's'):
        scale = max(1.0, np.max(np.abs(a.signals[name])))
        assert np.max(np.abs(a.signals[name] - b.signals[name])) / scale < 1e-9

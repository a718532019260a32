"""The vectorised batch simulator agrees with the single-run simulate on every run."""

from dataclasses import dataclass
import math
from pathlib import Path
import re
from typing import ClassVar

import numpy as np
from p15035_autopilot.control.autopilot import AutopilotConfig, LAWS
from p15035_autopilot.laws.law import AffineLaw
from p15035_autopilot.model.references import Reference
from p15035_autopilot.sim import batch
from p15035_autopilot.sim.batch import BatchPlant, RECORDED, simulate_batch
from p15035_autopilot.sim.simulation import Actuator, PlantOptions, simulate
import pytest

STEPS = 120
X0 = (1.0, 0.0, 0.0, 0.0)
REFERENCE = Reference('square', 10.0, 12.0)
# Mismatch, constant + sinusoidal matched disturbance, noise with distinct seeds.
OPTIONS = [PlantOptions(gain_scale=g, pole_scale=p, disturbance_deg=0.4,
                        disturbance_sine_deg=0.2, disturbance_period_s=7.0,
                        noise_deg=0.1, seed=s)
           for g, p, s in ((1.0, 1.0, 0), (0.6, 1.25, 7), (1.4, 0.75, 11))]


def _worst_difference(config, options, steps=STEPS):
    plant = BatchPlant.from_options(options, steps=steps, tau_s=config.tau_s, x0=X0)
    batch = simulate_batch(config, plant, steps=steps, reference=REFERENCE, record_states=True)
    worst = 0.0
    saturated = 0.0
    for i, o in enumerate(options):
        single = simulate(config, steps=steps, x0=X0, reference=REFERENCE, plant=o)
        for name in RECORDED:
            a, b = getattr(single, name), batch.signals[name][i]
            # Relative to the signal's size: the internal states reach ~1e3.
            worst = max(worst, np.max(np.abs(a - b)) / max(1.0, np.max(np.abs(a))))
        for a, b in ((single.x, batch.x[i]), (single.x_hat, batch.x_hat[i])):
            worst = max(worst, np.max(np.abs(a - b)) / max(1.0, np.max(np.abs(a))))
        saturated = max(saturated, np.mean(np.abs(single.dD - single.dD_demanded) > 1e-12))
    return worst, saturated


@dataclass(frozen=True, eq=False)
class _LeakyIntegralRoll(AffineLaw):
    """A law written only for this test: roll error, a leaky integral clamped at 2 deg."""

    name: ClassVar[str] = 'leaky'
    sliding: ClassVar[bool] = False
    outputs: ClassVar[tuple] = (('u', None),)
    memory: ClassVar[tuple] = (('integral', None),)
    A: np.ndarray
    C: np.ndarray

    @classmethod
    def from_config(cls, config, model):
        return cls(model.A, model.C)

    def linear(self, x, memory, r):
        phi = self.C[0] @ x
        return phi - r, r, 0.0 * r, 0.2 * (r - phi) - memory[0]

    def control(self, lin, memory, r, ops):
        return lin[3], None

    def advance(self, lin, memory, pending, demanded, applied, ops):
        return (ops.clip(0.9 * memory[0] + 0.05 * lin[0], -2.0, 2.0),)


def test_a_new_law_is_one_class_and_a_registry_entry(monkeypatch):
    """No batch code knows the law: single run and batch agree on a law they never saw."""
    monkeypatch.setitem(LAWS, 'leaky', _LeakyIntegralRoll)
    config = AutopilotConfig.of(law='leaky', elevon_limit_deg=2.0)
    worst, saturated = _worst_difference(config, OPTIONS)
    assert worst < 1e-9 and saturated > 0.02
    plant = BatchPlant.from_options(OPTIONS, steps=STEPS, tau_s=0.2, x0=X0)
    res = simulate_batch(config, plant, steps=STEPS, reference=REFERENCE)
    assert np.all(np.isfinite(res.dD)) and np.max(np.abs(res.dD)) <= 4.0 + 1e-12


def test_batch_reads_no_private_attribute_of_a_law_or_estimator():
    source = Path(batch.__file__).read_text()
    assert not re.findall(r'\b(law|est|estimator|self\.law|self\.est)\._[a-z]', source)


@pytest.mark.parametrize('law', sorted(LAWS))
@pytest.mark.parametrize('estimator', ['kalman', 'reconstruct', 'true'])
def test_batch_matches_single_run(law, estimator):
    config = AutopilotConfig.of(law=law, estimator=estimator, elevon_limit_deg=2.0)
    worst, saturated = _worst_difference(config, OPTIONS)
    assert worst < 1e-9
    # The limits really were active, so the clamp feedback is exercised.
    assert saturated > 0.02


@pytest.mark.parametrize('law', sorted(LAWS))
def test_batch_matches_single_run_with_delay_and_rate_limit(law):
    config = AutopilotConfig.of(law=law, elevon_limit_deg=3.0)
    options = [PlantOptions(gain_scale=g, disturbance_deg=0.5, noise_deg=0.05, seed=s,
                            delay_steps=1, rate_limit_deg_s=5.0)
               for g, s in ((1.0, 3), (0.8, 4))]
    worst, _ = _worst_difference(config, options, steps=80)
    assert worst < 1e-9


def test_batch_noise_is_the_single_run_stream():
    plant = BatchPlant.from_options([PlantOptions(noise_deg=0.2, seed=42)], steps=5, tau_s=0.2)
    rng = np.random.default_rng(42)
    expected = np.array([rng.normal(0.0, 0.2, size=2) for _ in range(5)])
    np.testing.assert_array_equal(plant.noise_deg[0], expected)


def test_actuator_delay_and_rate_limit():
    delayed = Actuator(delay_steps=1)
    assert [delayed.apply(v) for v in (1.0, 2.0, 3.0)] == [0.0, 1.0, 2.0]
    limited = Actuator(rate_limit_deg_s=5.0, tau_s=0.2)      # 1 deg per sample
    assert [limited.apply(v) for v in (3.0, 3.0, 3.0, -1.0)] == [1.0, 2.0, 3.0, 2.0]
    with pytest.raises(ValueError, match='delay_steps'):
        Actuator(delay_steps=-1)
    with pytest.raises(ValueError, match='rate_limit_deg_s'):
        Actuator(rate_limit_deg_s=0.0)


def test_default_plant_options_keep_simulate_unchanged():
    """Delay 0 and no rate limit: the plant receives exactly the mixer's dD."""
    config = AutopilotConfig.of(law='dsmc', estimator='true')
    a = simulate(config, steps=50, x0=(10, 0, 0, 0))
    b = simulate(config, steps=50, x0=(10, 0, 0, 0),
                 plant=PlantOptions(delay_steps=0, rate_limit_deg_s=math.inf))
    np.testing.assert_array_equal(a.phi, b.phi)
    # x(k+1) = A x(k) + b dD(k) exactly.
    A = np.vstack([[2.5391, -2.2558, 0.8478, -0.1312], np.eye(4)[:3]])
    np.testing.assert_allclose(a.x[1:], a.x[:-1] @ A.T + np.outer(a.dD[:-1], np.eye(4)[0]),
                               rtol=0, atol=1e-9)


def test_batch_refuses_bad_input():
    plant = BatchPlant.from_options([PlantOptions()], steps=10, tau_s=0.2)
    with pytest.raises(ValueError, match='shorter'):
        simulate_batch(AutopilotConfig.of(), plant, steps=20)
    with pytest.raises(ValueError, match='unknown signals'):
        simulate_batch(AutopilotConfig.of(), plant, steps=10, record=('nope',))
    with pytest.raises(ValueError, match='share'):
        BatchPlant.from_options([PlantOptions(), PlantOptions(delay_steps=1)], steps=5,
                                tau_s=0.2)


HARDER = [PlantOptions(gain_scale=g, disturbance_deg=0.3, noise_deg=0.05, seed=s,
                       rate_limit_deg_s=20.0, dead_band_deg=0.1, turbulence=level,
                       turbulence_channel='both', measurement_delay_s=0.2,
                       measurement_jitter_s=0.05)
          for g, s, level in ((1.0, 3, 'light'), (0.7, 4, 'moderate'), (1.3, 5, 'light'))]


@pytest.mark.parametrize('law', sorted(LAWS))
def test_batch_matches_single_run_with_turbulence_dead_band_and_jitter(law):
    config = AutopilotConfig.of(law=law, elevon_limit_deg=3.0)
    worst, _ = _worst_difference(config, HARDER, steps=100)
    assert worst < 1e-9


def test_actuator_dead_band_holds_small_changes():
    a = Actuator(dead_band_deg=0.5)
    assert [a.apply(v) for v in (0.4, 0.6, 0.9, 1.2, 0.0)] == [0.0, 0.6, 0.6, 1.2, 0.0]
    with pytest.raises(ValueError, match='dead_band_deg'):
        Actuator(dead_band_deg=-0.1)


def test_measurement_lag_reads_old_outputs():
    """One sample of delay without jitter: the controller reads y(k-1) exactly."""
    config = AutopilotConfig.of(law='pid')
    lagged = PlantOptions(measurement_delay_s=0.2, seed=1)
    lags = lagged.measurement_lags(10, 0.2)
    np.testing.assert_allclose(lags, 1.0)
    jittered = PlantOptions(measurement_delay_s=0.2, measurement_jitter_s=0.05, seed=1)
    lags = jittered.measurement_lags(2000, 0.2)
    assert 0.75 <= lags.min() < 0.76 and 1.24 < lags.max() <= 1.25
    r0 = simulate(config, steps=50, x0=X0, reference=REFERENCE)
    r1 = simulate(config, steps=50, x0=X0, reference=REFERENCE, plant=lagged)
    assert np.max(np.abs(r0.phi - r1.phi)) > 0.1            # the delay changes the loop
    with pytest.raises(ValueError, match='measurement_jitter_s <= measurement_delay_s'):
        PlantOptions(measurement_delay_s=0.1, measurement_jitter_s=0.2)


def test_plants_from_draws_are_the_per_run_plants():
    """The vectorised construction (perturbation, sequences) equals PlantOptions run by run."""
    from p15035_autopilot.sim.scenarios import load_scenario
    sc = load_scenario(Path(__file__).resolve().parents[1] / 'config' / 'scenarios'
                       / 'everything.yaml')
    plants = sc.draw(40, 100)
    fast = BatchPlant.from_draws(plants, steps=80, tau_s=0.2, x0=sc.x0)
    slow = BatchPlant.from_options([plants.options(i) for i in range(40)], steps=80,
                                   tau_s=0.2, x0=sc.x0)
    np.testing.assert_allclose(fast.A, slow.A, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(fast.b, slow.b, rtol=1e-15)
    for name in ('disturbance_deg', 'noise_deg', 'output_disturbance_deg',
                 'measurement_lags'):
        assert getattr(slow, name) is not None
        np.testing.assert_array_equal(getattr(fast, name), getattr(slow, name))
    assert (fast.delay_steps, fast.rate_limit_deg_s, fast.dead_band_deg) == (
        slow.delay_steps, slow.rate_limit_deg_s, slow.dead_band_deg)

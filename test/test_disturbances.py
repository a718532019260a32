"""Disturbance profiles and elevon faults: values, draws, and batch = simulate to 1e-9."""

import math

import numpy as np
from p15035_autopilot.control.autopilot import AutopilotConfig, LAWS
from p15035_autopilot.model import disturbances as dist
from p15035_autopilot.model.disturbances import Fault, Profile
from p15035_autopilot.model.references import Reference
from p15035_autopilot.sim.batch import BatchPlant, RECORDED, simulate_batch
from p15035_autopilot.sim.scenarios import parse_scenario, ScenarioError
from p15035_autopilot.sim.simulation import PlantOptions, simulate
import pytest

TAU = 0.2
T = np.arange(200) * TAU
PROFILES = {
    'constant': Profile('constant', size_deg=0.4),
    'step': Profile('step', size_deg=-0.6, time_s=8.0),
    'ramp': Profile('ramp', size_deg=0.8, time_s=5.0, duration_s=10.0),
    'sine': Profile('sine', size_deg=0.5, period_s=7.0, phase_deg=30.0, time_s=2.0),
    'gust': Profile('gust', size_deg=1.0, time_s=6.0, duration_s=4.0),
    'unmatched': Profile('step', channel='unmatched', size_deg=0.7, time_s=9.0),
}
FAULTS = {
    'loss': Fault('loss', 'left', time_s=7.0, loss=0.6),
    'stuck': Fault('stuck', 'right', time_s=9.0, angle_deg=2.5),
}


def test_profile_values_follow_their_definitions():
    step = PROFILES['step'].values(T)
    assert np.all(step[T < 8.0] == 0.0) and np.all(step[T >= 8.0] == -0.6)
    ramp = PROFILES['ramp'].values(T)
    assert ramp[50] == pytest.approx(0.4) and np.all(ramp[76:] == 0.8)
    assert np.all(np.diff(ramp) >= 0)
    gust = PROFILES['gust'].values(T)
    assert gust.max() == pytest.approx(1.0) and np.all(gust[(T < 6.0) | (T > 10.1)] == 0.0)
    assert np.argmax(gust) == 40
    sine = PROFILES['sine'].values(T)
    assert sine[10] == pytest.approx(0.5 * math.sin(math.radians(30.0)))
    assert np.max(np.abs(sine)) <= 0.5 + 1e-12
    for p in PROFILES.values():
        assert p.value(7.4) == pytest.approx(p.values(T)[37])


def test_fault_arrays_change_one_surface_from_its_onset():
    gain, offset = FAULTS['loss'].surface_arrays(100, TAU)
    assert np.all(gain[1] == 1.0) and np.all(offset == 0.0)
    assert np.all(gain[0, :35] == 1.0) and np.allclose(gain[0, 35:], 0.4)
    gain, offset = FAULTS['stuck'].surface_arrays(100, TAU)
    assert np.all(gain[1, 45:] == 0.0) and np.all(offset[1, 45:] == 2.5)
    assert np.all(gain[0] == 1.0)
    assert dist.apply_fault(gain, offset, 3.0, -3.0, 50) == pytest.approx(0.5)


def _worst(config, options, steps=150):
    plant = BatchPlant.from_options(options, steps=steps, tau_s=config.tau_s)
    ref = Reference('square', 10.0, 12.0)
    res = simulate_batch(config, plant, steps=steps, reference=ref)
    worst = 0.0
    for i, o in enumerate(options):
        single = simulate(config, steps=steps, reference=ref, plant=o)
        for name in RECORDED:
            a, b = getattr(single, name), res.signals[name][i]
            worst = max(worst, np.max(np.abs(a - b)) / max(1.0, np.max(np.abs(a))))
    return worst


@pytest.mark.parametrize('law', sorted(LAWS))
@pytest.mark.parametrize('case', [*PROFILES, *FAULTS, 'sum'])
def test_batch_matches_simulate_for_every_profile_and_fault(law, case):
    if case in FAULTS:
        extra = [{'fault': FAULTS[case]}, {'fault': None}, {'fault': FAULTS[case]}]
    elif case == 'sum':
        every = tuple(PROFILES.values())
        extra = [{'disturbances': every, 'fault': FAULTS['stuck']}, {'disturbances': every},
                 {'disturbances': every[:2], 'fault': FAULTS['loss']}]
    else:
        extra = [{'disturbances': (PROFILES[case],)}] * 3
    options = [PlantOptions(gain_scale=g, noise_deg=0.1, seed=s, **e)
               for (g, s), e in zip(((1.0, 1), (0.7, 2), (1.3, 3)), extra)]
    config = AutopilotConfig.of(law=law, elevon_limit_deg=12.0)
    assert _worst(config, options) < 1e-9


def test_a_fault_changes_the_closed_loop_and_a_profile_moves_the_roll():
    config = AutopilotConfig.of(law='dsmc-kf')
    base = simulate(config, steps=150, reference=Reference('step', 10.0))
    stuck = simulate(config, steps=150, reference=Reference('step', 10.0),
                     plant=PlantOptions(fault=Fault('stuck', 'left', 10.0, angle_deg=5.0)))
    assert np.allclose(stuck.phi[:50], base.phi[:50])
    assert np.max(np.abs(stuck.phi[50:] - base.phi[50:])) > 0.1
    step = simulate(config, steps=150, reference=Reference('step', 10.0),
                    plant=PlantOptions(disturbances=(PROFILES['step'],)))
    assert np.allclose(step.phi[:41], base.phi[:41])
    assert np.max(np.abs(step.phi[41:] - base.phi[41:])) > 0.05


SCENARIO = {
    'name': 'profiles', 'steps': 100, 'seed': 5,
    'plant': {'gain_scale': {'uniform': [0.5, 1.5]}, 'noise_deg': 0.1,
              'disturbances': [
                  {'kind': 'step', 'time_s': {'uniform': [5, 10]},
                   'size_deg': {'signed_uniform': [0.3, 0.8]}},
                  {'kind': 'sine', 'channel': 'unmatched', 'size_deg': 0.2,
                   'period_s': {'uniform': [5, 15]}}],
              'fault': {'kind': 'loss', 'surface': 'either', 'loss': {'uniform': [0.3, 0.7]},
                        'time_s': {'uniform': [4, 8]}}},
}


def test_scenario_draws_profiles_per_run_and_keeps_the_old_draws():
    sc = parse_scenario(SCENARIO)
    old = parse_scenario({**SCENARIO, 'plant': {'gain_scale': {'uniform': [0.5, 1.5]},
                                                'noise_deg': 0.1}})
    plants, plain = sc.sample_plants(200), old.sample_plants(200)
    assert [p.gain_scale for p in plants] == [p.gain_scale for p in plain]
    assert [p.seed for p in plants] == [p.seed for p in plain]
    sizes = np.array([p.disturbances[0].size_deg for p in plants])
    assert np.all((np.abs(sizes) >= 0.3) & (np.abs(sizes) <= 0.8))
    assert 60 < np.sum(sizes > 0) < 140
    losses = np.array([p.fault.loss for p in plants])
    assert np.all((losses >= 0.3) & (losses <= 0.7))
    assert {p.fault.surface for p in plants} == {'left', 'right'}
    assert sc.sample_plants(3, start=7) == plants[7:10]


def test_batch_plants_from_draws_equal_those_from_options():
    sc = parse_scenario({**SCENARIO, 'steps': 120})
    a = BatchPlant.from_draws(sc.draw(16, start=3), steps=120, tau_s=TAU)
    b = BatchPlant.from_options(sc.sample_plants(16, start=3), steps=120, tau_s=TAU)
    for name in ('A', 'b', 'disturbance_deg', 'output_disturbance_deg', 'fault_gain',
                 'fault_offset'):
        assert np.allclose(getattr(a, name), getattr(b, name), rtol=0, atol=1e-12), name
    assert np.any(a.fault_gain != 1.0) and np.any(a.output_disturbance_deg != 0.0)


@pytest.mark.parametrize('plant, words', [
    ({'disturbances': [{'kind': 'wobble'}]}, 'kind'),
    ({'disturbances': [{'kind': 'step', 'size': 1}]}, 'unknown keys'),
    ({'disturbances': [{'kind': 'gust', 'duration_s': 0}]}, 'duration_s'),
    ({'disturbances': [{'kind': 'step', 'time_s': {'uniform': [3, 1]}}]}, 'low <= high'),
    ({'fault': {'kind': 'loss', 'loss': 1.5}}, 'loss'),
    ({'fault': {'kind': 'stuck', 'surface': 'middle'}}, 'surface'),
])
def test_bad_profiles_are_refused_by_name(plant, words):
    with pytest.raises(ScenarioError, match=words):
        parse_scenario({'name': 'bad', 'plant': plant})


def test_plant_sim_parameters_draw_a_scenarios_profiles_and_fault(tmp_path):
    import yaml
    from p15035_autopilot.params.tables import defaults, plant_options
    path = tmp_path / 'sc.yaml'
    path.write_text(yaml.safe_dump({**SCENARIO, 'plant': {
        k: v for k, v in SCENARIO['plant'].items() if k != 'disturbances'} | {
        'disturbances': [SCENARIO['plant']['disturbances'][0]]}}))
    values = {**defaults('plant_sim'), 'disturbance_scenario': str(path),
              'disturbance_run': 4}
    options = plant_options(values)
    drawn = parse_scenario(yaml.safe_load(path.read_text())).sample_plants(1, start=4)[0]
    assert options.disturbances == drawn.disturbances and options.fault == drawn.fault
    sim = options.build(None, TAU)
    k = 60                                   # after the drawn step time (5-10 s)
    assert sim.disturbance(k) == pytest.approx(drawn.disturbances[0].size_deg)
    path.write_text(yaml.safe_dump(SCENARIO))          # has an unmatched profile
    with pytest.raises(ValueError, match='matched'):
        plant_options(values)

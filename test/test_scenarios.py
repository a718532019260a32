"""Scenario files: every shipped file loads, the robust set is what the issue says."""

import math
from pathlib import Path

import numpy as np
from p15035_autopilot.sim.scenarios import load_scenario, parse_scenario, ScenarioError, Uniform
import pytest
import yaml

SCENARIOS = Path(__file__).resolve().parents[1] / 'config' / 'scenarios'
EXPECTED = {'nominal', 'disturbance_constant', 'disturbance_sine', 'noise', 'limits', 'delay',
            'mismatch', 'robust', 'turbulence_matched_light', 'turbulence_matched_moderate',
            'turbulence_unmatched_light', 'turbulence_unmatched_moderate', 'actuator',
            'measurement_delay', 'everything'}


def test_every_shipped_scenario_loads():
    # battery*.yaml are batteries of scenarios (test/test_battery.py loads them).
    names = {load_scenario(p).name for p in SCENARIOS.glob('*.yaml')
             if not p.name.startswith('battery')}
    assert names == EXPECTED


def test_robust_set_is_the_issues():
    sc = load_scenario(SCENARIOS / 'robust.yaml')
    assert sc.plant['gain_scale'] == Uniform(0.5, 1.5)
    assert sc.plant['pole_scale'] == Uniform(0.7, 1.3)
    assert sc.plant['disturbance_deg'] == 0.5
    assert sc.plant['noise_deg'] == 0.2
    assert sc.config('pid').elevon_limit_deg == 20.0
    plants = sc.sample_plants(500)
    g = np.array([p.gain_scale for p in plants])
    s = np.array([p.pole_scale for p in plants])
    assert 0.5 <= g.min() < 0.52 and 1.48 < g.max() <= 1.5
    assert 0.7 <= s.min() < 0.72 and 1.28 < s.max() <= 1.3
    # Each run has its own noise stream: the study's seed and the run's index.
    assert {p.seed for p in plants} == {sc.seed}
    assert [p.run for p in plants] == list(range(500))
    noise = np.array([p.noise_sequence(50) for p in plants[:130]])
    assert noise.shape == (130, 50, 2) and len({round(v, 12) for v in noise[:, 0, 0]}) == 130
    assert 0.18 < np.std(noise) < 0.22
    # Fixed seed: the same draws every time, and a prefix of a longer study.
    again = sc.sample_plants(500)
    assert [p.gain_scale for p in again] == list(g)


def test_other_scenarios_set_their_feature():
    load = lambda name: load_scenario(SCENARIOS / f'{name}.yaml')    # noqa: E731
    assert load('delay').plant['delay_steps'] == 1
    assert load('limits').plant['rate_limit_deg_s'] == 10.0
    assert load('limits').config('dsmc').elevon_limit_deg == 1.5
    assert load('mismatch').plant['model'] == 'factored'
    assert load('mismatch').config('dsmc').model == 'printed'
    assert load('disturbance_sine').plant['disturbance_sine_deg'] == 0.5
    assert load('nominal').spec.settling_band_pct == 2.0


def _base():
    return yaml.safe_load((SCENARIOS / 'robust.yaml').read_text())


@pytest.mark.parametrize('change,match', [
    ({'bogus': 1}, 'unknown keys'),
    ({'plant': {'gain_scale': {'uniform': [1.5, 0.5]}}}, 'low <= high'),
    ({'plant': {'gain_scale': -1}}, 'gain_scale > 0'),
    ({'plant': {'noise_deg': {'normal': [0, 1]}}}, 'uniform'),
    ({'plant': {'delay_steps': 0.5}}, 'delay_steps'),
    ({'plant': {'seed': 3}}, 'unknown plant keys'),
    ({'controller': {'law': 'pid'}}, 'unknown controller keys'),
    ({'controller': {'q_per_s': 10.0}}, '1 - q\\*tau'),
    ({'steps': 0}, 'steps'),
    ({'reference': 'zigzag:1'}, 'reference'),
    ({'spec': {'overshoot_pct': -1}}, 'overshoot_pct'),
    ({'x0': [1, 2]}, 'x0'),
])
def test_invalid_scenarios_are_refused_by_name(change, match):
    data = _base()
    data.update(change)
    with pytest.raises(ScenarioError, match=match):
        parse_scenario(data, 'test.yaml')


def test_missing_and_malformed_files(tmp_path):
    with pytest.raises(ScenarioError, match='cannot read'):
        load_scenario(tmp_path / 'nope.yaml')
    bad = tmp_path / 'bad.yaml'
    bad.write_text('name: [unclosed')
    with pytest.raises(ScenarioError, match='not valid YAML'):
        load_scenario(bad)
    listy = tmp_path / 'list.yaml'
    listy.write_text('- 1\n- 2\n')
    with pytest.raises(ScenarioError, match='mapping'):
        load_scenario(listy)


def test_inf_rate_limit_accepted():
    data = _base()
    data['plant'] = {'rate_limit_deg_s': float('inf')}
    assert math.isinf(parse_scenario(data).plant['rate_limit_deg_s'])


def test_harder_scenarios_set_their_feature():
    load = lambda name: load_scenario(SCENARIOS / f'{name}.yaml')    # noqa: E731
    assert load('turbulence_matched_light').plant['turbulence'] == 'light'
    assert load('turbulence_unmatched_moderate').plant['turbulence_channel'] == 'unmatched'
    assert load('actuator').plant['dead_band_deg'] == 0.2
    assert load('measurement_delay').plant['measurement_jitter_s'] == 0.05
    every = load('everything').plant
    assert every['turbulence_channel'] == 'both' and every['rate_limit_deg_s'] == 30.0
    with pytest.raises(ScenarioError, match='turbulence'):
        parse_scenario({'name': 'x', 'plant': {'turbulence': 'gale'}})


def test_block_draws_do_not_depend_on_the_chunking():
    """Runs drawn in any cut (across the 128-run blocks) are the runs of the whole draw."""
    from p15035_autopilot.model.draws import BLOCK_RUNS
    sc = load_scenario(SCENARIOS / 'everything.yaml')
    whole = sc.draw(300)
    for start, runs in ((0, 1), (5, 7), (BLOCK_RUNS - 3, 9), (250, 50)):
        part = sc.draw(runs, start)
        for name in ('gain_scale', 'pole_scale'):
            assert np.array_equal(part.value(name), whole.value(name)[start:start + runs])
        assert np.array_equal(part.noise_sequences(60),
                              whole.noise_sequences(60)[..., start:start + runs])
        assert np.array_equal(part.measurement_lags(60, 0.2),
                              whole.measurement_lags(60, 0.2)[:, start:start + runs])
        assert np.array_equal(part.matched_sequences(60, 0.2),
                              whole.matched_sequences(60, 0.2)[:, start:start + runs])
        # One run alone (its PlantOptions) draws the same numbers.
        one = part.options(runs - 1)
        assert one.run == start + runs - 1
        assert np.array_equal(one.matched_sequence(60, 0.2),
                              whole.matched_sequences(60, 0.2)[:, one.run])
    # A shorter run reads a prefix of a longer one's sequences.
    assert np.array_equal(whole.noise_sequences(30), whole.noise_sequences(60)[:30])

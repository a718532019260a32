"""Scenarios and batteries carried to another loop rate, and ``p15035 tune`` at 20 Hz."""

import json
from pathlib import Path

from p15035_autopilot.cli.main import main
from p15035_autopilot.flight.aircraft import find_aircraft
from p15035_autopilot.flight.fly import write_prior
from p15035_autopilot.params.files import read_params
from p15035_autopilot.study.at_rate import at_rate
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
FLIGHT = ROOT / 'config' / 'scenarios' / 'battery_flight_x8.yaml'


@pytest.fixture(scope='module')
def model_20hz(tmp_path_factory):
    return write_prior(find_aircraft('x8'), tmp_path_factory.mktemp('rate') / 'p20.yaml',
                       0.05)


def test_at_rate_keeps_the_seconds_and_replaces_every_model(model_20hz):
    data = yaml.safe_load(FLIGHT.read_text())
    fast = at_rate(data, model_20hz)
    assert fast['base']['steps'] == 4 * data['base']['steps']      # 60 s either way
    assert fast['base']['controller']['model'] == str(model_20hz)
    assert fast['base']['plant']['model'] == str(model_20hz)
    assert fast['settle_s'] == data['settle_s']
    assert fast['families'] == data['families']    # no family names a model or steps
    assert data['base']['controller']['model'] != str(model_20hz)    # the input kept
    scenario = at_rate({'steps': 10, 'controller': {'model': data['base']['plant']['model']},
                        'plant': {'turbulence': 'light'}}, model_20hz)
    assert scenario['steps'] == 40 and scenario['plant']['turbulence'] == 'light'
    with pytest.raises(ValueError, match='no controller model'):
        at_rate({'steps': 10, 'controller': {}}, model_20hz)


def test_tune_at_20_hz(model_20hz, tmp_path, capsys):
    data = at_rate(yaml.safe_load(FLIGHT.read_text()), model_20hz)
    data['families'] = [f for f in data['families']
                        if f['name'] in ('turbulence_light_matched', 'step',
                                         'turbulence_light_unmatched')]
    battery = tmp_path / 'battery.yaml'
    battery.write_text(yaml.safe_dump(data, sort_keys=False))
    out = tmp_path / 'tuned'
    assert main(['tune', '--battery', str(battery), '--laws', 'pid', '--budget', '8',
                 '--train-runs', '4', '--out', str(out), '--json']) == 0
    report = json.loads(capsys.readouterr().out)
    law, changes = read_params(out / 'pid.yaml')
    assert law == 'pid' and set(changes) >= {'pid_kp_s', 'pid_ki'}
    pid = report['laws']['pid']
    # Differential evolution keeps its start in the population: never worse than it.
    assert pid['training']['objective'] <= pid['start']['training']['objective']
    # The runs are 60 s at 20 Hz: the design model's period is the 20 Hz one.
    from p15035_autopilot.study.battery import load_battery
    assert load_battery(battery).families[0].scenario.config('pid').tau_s == 0.05


def test_the_shipped_50_hz_battery_is_the_flight_battery_carried_to_50_hz():
    """battery_flight_x8_50hz.yaml is at_rate(battery_flight_x8.yaml, 50 Hz model)."""
    from p15035_autopilot.model.plant import get_model
    model = 'data/aircraft/x8/identified_model_50hz.yaml'
    assert get_model(str(ROOT / model)).tau_s == 0.02
    shipped = yaml.safe_load((ROOT / 'config' / 'scenarios'
                              / 'battery_flight_x8_50hz.yaml').read_text())
    want = at_rate(yaml.safe_load(FLIGHT.read_text()), str(ROOT / model))
    for section in [want['base']] + want['families']:
        for key in ('controller', 'plant'):
            if 'model' in section.get(key, {}):
                section[key]['model'] = model        # the shipped file names it from ROOT
    shipped.pop('description'), want.pop('description')
    assert shipped == want
    assert shipped['base']['steps'] == 3000            # 60 s at 50 Hz
    tuned = json.loads((ROOT / 'config' / 'tuned' / 'battery' / 'x8_50hz'
                        / 'tune.json').read_text())
    assert tuned['battery_file'] == 'config/scenarios/battery_flight_x8_50hz.yaml'
    # pid and dsmc-kf by the same procedure: budget, runs per family and seed.
    assert tuned['budget'] == 60 and tuned['train_runs_per_family'] == 24
    assert tuned['training_seed'] == 15035 and sorted(tuned['laws']) == ['dsmc-kf', 'pid']

"""Flights with tuned sets, disturbance profiles and elevon faults; the heavier X8."""

import json
from pathlib import Path

from p15035_autopilot.cli.fly import add_parser, flight_config
from p15035_autopilot.cli.main import main
from p15035_autopilot.control.autopilot import AutopilotConfig
from p15035_autopilot.flight import aircraft as ac
from p15035_autopilot.flight.fly import fly
from p15035_autopilot.model.disturbances import Fault, Profile
from p15035_autopilot.model.references import parse_reference
from p15035_autopilot.params.files import read_params
import pytest

jsbsim = pytest.importorskip('jsbsim', reason='the flight studies need the jsbsim package')
ROOT = Path(__file__).resolve().parents[1]
ROBUST = ROOT / 'config' / 'tuned' / 'robust'
MODEL = ROOT / 'data' / 'aircraft' / 'x8' / 'identified_model.yaml'


@pytest.fixture(scope='module')
def x8():
    return ac.find_aircraft('x8')


def _parse(argv):
    import argparse
    p = argparse.ArgumentParser()
    add_parser(p.add_subparsers(dest='command'))
    return p.parse_args(['fly', *argv])


def test_fly_params_dir_takes_the_law_file_and_file_takes_its_law(tmp_path, x8):
    args = _parse(['--law', 'pid', '--params', str(ROBUST), '--model', str(MODEL),
                   '--out', str(tmp_path)])
    config = flight_config(args, x8)
    _, changes = read_params(ROBUST / 'pid.yaml')
    assert config.law == 'pid'
    for k, v in changes.items():
        assert getattr(config, k) == v
    args = _parse(['--law', 'pid', '--params', str(ROBUST / 'dsmc-kf.yaml'), '--model',
                   str(MODEL), '--out', str(tmp_path)])
    assert flight_config(args, x8).law == 'dsmc-kf'


def test_fly_params_dir_without_the_law_is_one_line(tmp_path, capsys):
    (tmp_path / 'sets').mkdir()
    (tmp_path / 'sets' / 'pid.yaml').write_text((ROBUST / 'pid.yaml').read_text())
    with pytest.raises(SystemExit) as exc:
        main(['fly', '--law', 'dsmc', '--params', str(tmp_path / 'sets'), '--out',
              str(tmp_path / 'o')])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert 'no dsmc.yaml' in err and 'Traceback' not in err


def test_a_stuck_elevon_and_a_step_change_the_flight_only_after_their_onset(x8):
    config = AutopilotConfig.of(law='pid', model=str(MODEL))
    ref = parse_reference('step:10')
    base = fly(x8, config, ref, duration_s=16)
    stuck = fly(x8, config, ref, duration_s=16, fault=Fault('stuck', 'left', 8.0,
                                                            angle_deg=2.0))
    step = fly(x8, config, ref, duration_s=16,
               disturbances=(Profile('step', size_deg=1.0, time_s=8.0),))
    phi0 = base.column('phi')
    for other in (stuck, step):
        phi = other.column('phi')
        n = min(phi.size, phi0.size)
        assert abs(phi[40] - phi0[40]) < 1e-9                    # t = 8 s, before onset
        assert other.diverged or max(abs(phi[45:n] - phi0[45:n])) > 0.2
    with pytest.raises(ValueError, match='matched'):
        fly(x8, config, ref, duration_s=1,
            disturbances=(Profile('step', channel='unmatched', size_deg=1.0),))


def test_heavier_variant_is_heavier_and_rolls_less_per_dD(tmp_path, capsys):
    heavy = ac.find_aircraft('x8_heavy')
    assert heavy.name == 'x8_heavy'
    text = (ROOT / 'data' / 'aircraft' / 'x8_heavy' / 'x8_heavy.xml').read_text()
    assert '4.205' in text and '1.7206' in text and '0.0961504' in text
    out = {}
    for name in ('x8', 'x8_heavy'):
        assert main(['fly', '--aircraft', name, '--law', 'pid', '--model', str(MODEL),
                     '--excite', '3211:2', '--duration-s', '8', '--out',
                     str(tmp_path / name), '--no-figures', '--json']) == 0
        out[name] = json.loads(capsys.readouterr().out)
    assert out['x8_heavy']['diverged'] is False
    assert out['x8_heavy']['max_abs_roll_deg'] < out['x8']['max_abs_roll_deg']

"""p15035 tune and tuned-parameter files: invariants of the procedure, validation on load."""

import json
from pathlib import Path

import numpy as np
from p15035_autopilot.cli.main import main
from p15035_autopilot.control.autopilot import AutopilotConfig
from p15035_autopilot.params.files import load_params, ParamsError, parse_params, read_params
from p15035_autopilot.sim.scenarios import load_scenario
from p15035_autopilot.sim.simulation import simulate
from p15035_autopilot.study.tune import _de_shape, changes_of, point_of, score, SPACES, tune_law
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
ROBUST = ROOT / 'config' / 'scenarios' / 'robust.yaml'
TUNED = ROOT / 'config' / 'tuned' / 'robust'


def _file(body: dict) -> dict:
    return {'controller': {'ros__parameters': body}}


@pytest.mark.parametrize('body, message', [
    ({'law': 'pid', 'pid_kp_typo': 0.1}, "unknown key 'pid_kp_typo'"),
    ({'law': 'pid', 'pid_kp_s': 'fast'}, 'pid_kp_s must be of type float'),
    ({'law': 'pid', 'pid_kp_s': -0.1}, '0 <= pid_kp_s failed'),
    ({'law': 'pid', 'pid_kp': 0.1}, 'pid_kp renamed to pid_kp_s'),
    ({'law': 'dsmc', 'q': 0.1}, 'q renamed to q_per_s'),
    ({'law': 'pid', 'trigger': 'sometimes'}, 'trigger must be one of'),
    ({'law': 'dsmc', 'sliding_poles': [0.5, 0.5]}, 'sliding_poles needs 3 values'),
    ({'law': 'dsmc', 'sliding_poles': [0.5, 0.5, 1.2]}, '-1 < sliding_poles < 1 failed'),
    ({'law': 'dsmc', 'q_per_s': 6.0}, '1 - q*tau'),
    ({'law': 'nope'}, 'law must be one of'),
])
def test_bad_parameter_files_are_refused_naming_the_key(body, message):
    with pytest.raises(ParamsError, match=message.replace('(', r'\(').replace(')', r'\)')
                       .replace('[', r'\[').replace(']', r'\]').replace('*', r'\*')):
        parse_params(_file(body), 'f.yaml')


def test_parameter_file_sections():
    body = {'law': 'pid', 'pid_ki': 0.2, 'pid_kp_s': 0.3}
    assert parse_params({'/**': {'ros__parameters': body}}) == (
        'pid', {'pid_ki': 0.2, 'pid_kp_s': 0.3})
    # rcl's node-name rules; node wiring is checked and left out of the changes.
    for key in ('controller', '/controller', '/**', '/**/controller', '/wing1/controller'):
        assert parse_params({key: {'ros__parameters': dict(body, trigger='imu')}}) == (
            'pid', {'pid_ki': 0.2, 'pid_kp_s': 0.3})
    assert parse_params(_file({'pid_ki': 0.1})) == (None, {'pid_ki': 0.1})
    with pytest.raises(ParamsError, match='no section for the controller node'):
        parse_params({'plant_sim': {'ros__parameters': {'law': 'pid'}}})
    with pytest.raises(ParamsError, match='exactly a ros__parameters mapping'):
        parse_params({'controller': {'law': 'pid'}})


def test_the_documented_example_file_loads():
    """The example in params/files.py's docstring is a file its own parser accepts."""
    from p15035_autopilot.params import files
    block = files.__doc__.split('::', 1)[1].split('\n\n')[1]
    lines = [line[4:] for line in block.splitlines() if line.strip() != '...']
    law, changes = parse_params(yaml.safe_load('\n'.join(lines)))
    assert law == 'pid' and changes == {'pid_time_constant_s': 0.61, 'pid_kp_s': 0.12}


def test_directory_file_names_must_match_the_law(tmp_path):
    (tmp_path / 'lqr.yaml').write_text(yaml.safe_dump(_file({'law': 'pid'})))
    with pytest.raises(ParamsError, match="law 'pid' differs from the file name 'lqr'"):
        load_params(tmp_path)
    with pytest.raises(ParamsError, match='no such file'):
        load_params(tmp_path / 'missing.yaml')


def test_search_space_round_trip():
    for law in SPACES:
        x = point_of(law, AutopilotConfig.of(law=law))
        again = point_of(law, AutopilotConfig.of(law=law).with_changes(**changes_of(law, x)))
        assert np.allclose(x, again)
    for dims in (3, 4, 5):
        popsize, maxiter = _de_shape(dims, 200)
        assert 150 <= popsize * dims * (maxiter + 1) <= 200


def test_objective_orders_success_first():
    ok = {'success': np.ones(10, bool), 'rms_tracking_error_deg': np.full(10, 2.0),
          'total_variation_deg': np.full(10, 10.0), 'max_abs_dD_deg': np.full(10, 5.0)}
    worse = dict(ok, success=np.r_[np.ones(9, bool), False],
                 rms_tracking_error_deg=np.full(10, 0.5))
    capped = dict(ok, total_variation_deg=np.full(10, 120.0))
    assert score(ok)['objective'] == pytest.approx(2.0)
    assert score(worse)['objective'] > score(ok)['objective']
    assert score(capped)['objective'] == pytest.approx(2.0 + 10.0)


def test_tuning_never_ends_worse_than_its_start():
    """The start point is a member of the population and DE keeps the best member."""
    sc = load_scenario(ROBUST)
    r = tune_law(sc, 'pid', budget=12, train_runs=16)
    assert r['evaluations'] <= 12
    assert r['training']['objective'] <= r['start']['training']['objective']


def test_tune_writes_loadable_files_and_simulate_uses_them(tmp_path, capsys):
    out = tmp_path / 'tune'
    assert main(['tune', '--scenario', str(ROBUST), '--laws', 'lqr,dsmc', '--budget', '9',
                 '--train-runs', '8', '--out', str(out), '--json']) == 0
    report = json.loads(capsys.readouterr().out)
    assert set(report['laws']) == {'lqr', 'dsmc'} and report['training_seed'] == 15035
    params, sources = load_params(out)
    assert set(params) == {'lqr', 'dsmc'}
    law, changes = read_params(out / 'dsmc.yaml')
    data = yaml.safe_load((out / 'dsmc.yaml').read_text())
    assert data['controller']['ros__parameters']['law'] == 'dsmc'    # ROS params-file form
    assert main(['simulate', '--params', str(out / 'dsmc.yaml'), '--estimator', 'true',
                 '--json']) == 0
    via_cli = json.loads(capsys.readouterr().out)
    direct = simulate(AutopilotConfig.of(law='dsmc', estimator='true', **changes),
                      steps=via_cli['steps'], x0=(10.0, 0.0, 0.0, 0.0))
    assert via_cli['eps'] == changes['eps']
    assert via_cli['phi_final_deg'] == pytest.approx(float(direct.phi[-1]), abs=1e-12)


def test_shipped_tuned_sets_load():
    params, sources = load_params(TUNED)
    assert set(params) == {'dsmc', 'mrsmc', 'dsmc-de', 'pid', 'lqr', 'dsmc-kf', 'dsmc-hold'}
    # Gao's switching gain must beat the 0.5 deg disturbance: tuning raised the paper's 0.3.
    assert params['dsmc']['eps'] > 0.3


def test_tuned_file_is_a_controller_parameter_file(tmp_path):
    """What the node reads with --ros-args --params-file: its own table accepts the file."""
    from p15035_autopilot.params.tables import autopilot_config, check_values, load_parameters
    from p15035_autopilot.params.files import to_yaml
    changes = {'q_per_s': 1.2, 'eps': 0.8, 'sliding_poles': (0.9, 0.4, 0.4),
               'boundary_layer': 1.5, 'disturbance_var_deg2': 2e-3, 'lqr_q_state': 1e-6}
    path = tmp_path / 'dsmc-kf.yaml'
    path.write_text(to_yaml('dsmc-kf', changes, 'header'))
    values = load_parameters(path, 'controller')
    check_values('controller', values)
    config = autopilot_config(values)
    assert config.law == 'dsmc-kf' and config.boundary_layer == 1.5
    assert config.sliding_poles == (0.9, 0.4, 0.4) and config.q_per_s == 1.2
    assert read_params(path) == ('dsmc-kf', changes)
    assert 'e-0' not in path.read_text()     # rclpy would read 1e-06 back as a string

"""Model quality gates (issue 18.2): identify refuses garbage, the controller and fly too."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from p15035_autopilot.cli.main import main
from p15035_autopilot.model.plant import check_qualified, unqualified, UnqualifiedModel
from p15035_autopilot.study.identify import MIN_HELD_OUT_ROLL_VAF_PERCENT
import pytest
from support.flight_logs import paper_form_log
import yaml


def _csv(path: Path, t, phi, psi, u) -> Path:
    lines = ['k,t,phi,psi,dD'] + [','.join([str(k)] + [repr(float(v)) for v in row])
                                  for k, row in enumerate(zip(t, phi, psi, u))]
    path.write_text('\n'.join(lines) + '\n')
    return path


def _logs(tmp_path: Path) -> dict:
    t, phi, psi, u, _, _ = paper_form_log()
    rng = np.random.default_rng(1)
    n = len(t)
    return {
        'noise': _csv(tmp_path / 'noise.csv', t, rng.standard_normal(n),
                      rng.standard_normal(n), u),
        'constant': _csv(tmp_path / 'const.csv', t, phi, psi,
                         2.0 + 1e-3 * np.sign(rng.standard_normal(n))),
        'scaled': _csv(tmp_path / 'scaled.csv', t, phi, psi, u * 1e300),
        'good': _csv(tmp_path / 'good.csv', t, phi, psi, u),
        # roll buried in noise of twice its size: a stable model that explains 20 %
        'noisy': _csv(tmp_path / 'noisy.csv', t,
                      phi + 2.0 * np.std(phi) * np.random.default_rng(2).standard_normal(n),
                      psi, u),
    }


@pytest.mark.parametrize('kind, figure', [('noise', 'held-out roll VAF'),
                                          ('constant', 'held-out roll VAF'),
                                          ('scaled', 'held-out roll VAF')])
def test_identify_refuses_garbage_naming_the_figure(tmp_path, capsys, kind, figure):
    log = _logs(tmp_path)[kind]
    out = tmp_path / 'model.yaml'
    assert main(['identify', '--log', str(log), '--out', str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    threshold = f'< {MIN_HELD_OUT_ROLL_VAF_PERCENT:g} %'
    assert len(err) == 1 and figure in err[0] and threshold in err[0]
    assert not out.exists() and not out.with_suffix('.png').exists()


def test_constant_input_fails_the_excitation_gate_too(tmp_path, capsys):
    out = tmp_path / 'model.yaml'
    assert main(['identify', '--log', str(_logs(tmp_path)['constant']), '--out', str(out),
                 '--force', '--json']) == 0
    q = json.loads(capsys.readouterr().out)['qualification']
    assert any('excitation' in f for f in q['failed']), q


def test_force_writes_the_figures_and_the_controller_refuses_it(tmp_path, capsys):
    out = tmp_path / 'model.yaml'
    assert main(['identify', '--log', str(_logs(tmp_path)['noisy']), '--out', str(out),
                 '--force']) == 0
    assert 'warning: written with --force' in capsys.readouterr().err
    q = yaml.safe_load(out.read_text())['report']['qualification']
    assert q['qualified'] is False and 'warning' in q
    assert q['figures']['held_out_roll_vaf_percent'] < MIN_HELD_OUT_ROLL_VAF_PERCENT
    with pytest.raises(UnqualifiedModel, match='allow_unqualified_model'):
        check_qualified(str(out))
    check_qualified(str(out), allow=True)
    # fly refuses it as well, unless told otherwise
    with pytest.raises(SystemExit) as exc:
        main(['fly', '--model', str(out), '--out', str(tmp_path / 'fly'), '--duration-s', '1'])
    assert exc.value.code == 2
    assert 'failed its identification gates (held-out roll VAF' in capsys.readouterr().err


def test_a_good_log_is_qualified_and_flown(tmp_path, capsys):
    out = tmp_path / 'model.yaml'
    assert main(['identify', '--log', str(_logs(tmp_path)['good']), '--out', str(out)]) == 0
    q = yaml.safe_load(out.read_text())['report']['qualification']
    assert q['qualified'] is True and q['failed'] == []
    assert unqualified(str(out)) == '' and unqualified('printed') == ''


def test_a_file_without_figures_is_unqualified(tmp_path):
    from p15035_autopilot.model.plant import printed_model
    m = printed_model()
    path = tmp_path / 'hand.yaml'
    path.write_text(yaml.safe_dump({'format': 'p15035-lateral-model/1', 'tau_s': m.tau_s,
                                    'A': m.A.tolist(), 'b': m.b.tolist(), 'C': m.C.tolist()}))
    assert 'carries no identification figures' in unqualified(str(path))


def test_orders_beyond_the_limit_are_refused_before_any_solve(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(['identify', '--log', str(_logs(tmp_path)['good']), '--out',
              str(tmp_path / 'm.yaml'), '--order', '600'])
    assert exc.value.code == 2 and 'order <= 12' in capsys.readouterr().err


# --- what the log says about the vehicle and its outputs ----------------------------------

def _signals():
    t, phi, psi, u, _, _ = paper_form_log()
    return t, phi, psi, u


def test_a_multicopter_ulog_is_refused_naming_what_it_is(tmp_path):
    pytest.importorskip('pyulog', reason='ULog reading needs pyulog')
    from msg_adapters import flight_logs
    from support.flight_logs import write_ulog
    t, phi, psi, u = _signals()
    # A quadrotor: its outputs 1-2 are motors, around 0.5 normalised thrust.
    quad = write_ulog(tmp_path / 'quad.ulg', t, phi, psi, 0.5 + u / 50.0, 0.5 - u / 50.0,
                      params={'MAV_TYPE': 2, 'CA_AIRFRAME': 0})
    with pytest.raises(flight_logs.LogError, match=r'MAV_TYPE 2 \(quadrotor\)'):
        flight_logs.load_log(quad, channels=(1, 2), range_deg=25.0)
    # A fixed wing whose servo 1 is an aileron: the role is named.
    wing = write_ulog(tmp_path / 'wing.ulg', t, phi, psi, u / 50.0, -u / 50.0,
                      params={'MAV_TYPE': 1, 'CA_AIRFRAME': 1, 'CA_SV_CS0_TYPE': 1,
                              'CA_SV_CS1_TYPE': 6})
    with pytest.raises(flight_logs.LogError, match='servo 1 is a left aileron'):
        flight_logs.load_log(wing, channels=(1, 2), range_deg=25.0)
    ok = write_ulog(tmp_path / 'ok.ulg', t, phi, psi, u / 50.0, -u / 50.0,
                    params={'MAV_TYPE': 1, 'CA_AIRFRAME': 1, 'CA_SV_CS0_TYPE': 5,
                            'CA_SV_CS1_TYPE': 6})
    assert len(flight_logs.load_log(ok, channels=(1, 2), range_deg=25.0).u) > 100
    pwm = write_ulog(tmp_path / 'pwm.ulg', t, phi, psi, u / 50.0, -u / 50.0, servos=False,
                     params={'MAV_TYPE': 1, 'PWM_MAIN_FUNC1': 101})
    with pytest.raises(flight_logs.LogError, match='output 1 is motor 1'):
        flight_logs.load_log(pwm, channels=(1, 2), range_deg=25.0)


def test_a_copter_dataflash_log_and_motor_outputs_are_refused(tmp_path):
    from msg_adapters import flight_logs
    from support.flight_logs import write_dataflash
    t, phi, psi, u = _signals()
    pwm = (1500 + 10 * u, 1500 - 10 * u)
    copter = write_dataflash(tmp_path / 'copter.bin', t, phi, psi, *pwm,
                             firmware='ArduCopter V4.5.1 (abc)')
    with pytest.raises(flight_logs.LogError, match='ArduCopter'):
        flight_logs.load_log(copter, channels=(1, 2), range_deg=25.0)
    motors = write_dataflash(tmp_path / 'motors.bin', t, phi, psi, *pwm,
                             params={'SERVO1_FUNCTION': 33, 'SERVO2_FUNCTION': 78},
                             firmware='ArduPlane V4.5.1 (abc)')
    with pytest.raises(flight_logs.LogError, match='output 1 is motor 1'):
        flight_logs.load_log(motors, channels=(1, 2), range_deg=25.0)
    plane = write_dataflash(tmp_path / 'plane.bin', t, phi, psi, *pwm,
                            params={'SERVO1_FUNCTION': 77, 'SERVO2_FUNCTION': 78},
                            firmware='ArduPlane V4.5.1 (abc)')
    assert len(flight_logs.load_log(plane, channels=(1, 2), range_deg=25.0).u) > 100

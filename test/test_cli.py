"""The p15035 command: the issue's done-when numbers, figures, and usage errors."""

import json
from pathlib import Path
import subprocess
import sys

from p15035_autopilot.cli.main import main
import pytest


def _simulate(capsys, *args):
    assert main(['simulate', *args, '--json']) == 0
    return json.loads(capsys.readouterr().out)


def test_dsmc_reports_the_papers_band(capsys):
    out = _simulate(capsys, '--law', 'dsmc', '--estimator', 'true')
    assert round(out['qsm_band_measured'], 4) == 0.0625
    assert abs(out['qsm_band_measured'] - 0.0625) < 1e-9
    assert round(out['qsm_band_theory'], 4) == 0.1304
    assert out['qsm_band_invariant'] == pytest.approx(0.06)
    assert out['qsm_cycle_theory'] == pytest.approx(0.0625)
    assert out['max_abs_s_after_crossing'] <= out['qsm_band_invariant']
    assert out['reaching_step'] > 0
    assert out['max_abs_tracking_error_deg'] is None
    for key in ('law', 'steps', 'q_per_s', 'eps', 'tau', 'phi_final_deg', 'psi_final_deg',
                'max_abs_dD_deg'):
        assert key in out


def test_mrsmc_tracks_exactly(capsys):
    out = _simulate(capsys, '--law', 'mrsmc', '--estimator', 'true')
    assert out['max_abs_tracking_error_deg'] <= 1e-9


def test_dsmc_de_under_disturbance(capsys):
    out = _simulate(capsys, '--law', 'dsmc-de', '--estimator', 'true', '--disturbance', '0.5')
    assert abs(out['phi_final_deg']) < 0.01
    gao = _simulate(capsys, '--law', 'dsmc', '--estimator', 'true', '--disturbance', '0.5',
                    '--steps', '600')
    assert gao['phi_final_deg'] == pytest.approx(0.748, abs=1e-3)


def test_trajectory_csv(tmp_path, capsys):
    out = _simulate(capsys, '--law', 'dsmc', '--steps', '50', '--out', str(tmp_path),
                    '--sliding-poles', '0.4,0.5,0.6', '--x0', '1,2,3,4', '--model', 'factored',
                    '--noise', '0.01', '--reference', 'square:2:4')
    lines = Path(out['trajectory_csv']).read_text().splitlines()
    assert lines[0] == 'k,t,phi,psi,phi_ref,psi_ref,roll_command,s,dD,dL,dR'
    assert len(lines) == 51
    row = [float(v) for v in lines[1].split(',')]
    assert row[-3] == pytest.approx(row[-2] - row[-1])   # dD = dL - dR


def test_figures(tmp_path, capsys):
    assert main(['figures', '--out', str(tmp_path)]) == 0
    pngs = sorted(p.name for p in tmp_path.glob('*.png'))
    assert len(pngs) == 5 and all(n.startswith('fig') for n in pngs)
    assert all((tmp_path / n).stat().st_size > 10_000 for n in pngs)


def test_old_flags_are_refused_with_the_new_name(capsys):
    for old, new in (('--q', '--q-per-s'), ('--pid-kp', '--pid-kp-s'),
                     ('--poles', '--sliding-poles'), ('--limit-deg', '--elevon-limit-deg')):
        with pytest.raises(SystemExit) as info:
            main(['simulate', old, '0.1'])
        assert info.value.code == 2
        assert f'{old} renamed to {new}' in capsys.readouterr().err


@pytest.mark.parametrize('argv', [
    ['simulate', '--law', 'pidx'],
    ['simulate', '--sliding-poles', '0.5,0.5'],
    ['simulate', '--steps', '0'],
    ['simulate', '--x0', '1,2,three,4'],
    ['simulate', '--reference', 'triangle:1:2'],
    ['simulate', '--eps', '-1'],
    ['simulate', '--q-per-s', '5'],
    ['simulate', '--sliding-poles', '1.5,0.5,0.5'],
    ['frobnicate'],
    [],
])
def test_bad_arguments_give_usage_and_exit_2(argv, capsys):
    with pytest.raises(SystemExit) as info:
        main(argv)
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert 'usage:' in err and 'Traceback' not in err


def test_console_script_exit_code():
    exe = Path(sys.executable).with_name('p15035')
    if not exe.exists():
        pytest.skip('p15035 console script not installed in this environment (make setup)')
    proc = subprocess.run([str(exe), 'simulate', '--eps', '0'], capture_output=True, text=True)
    assert proc.returncode == 2
    assert '0 < eps failed' in proc.stderr and 'Traceback' not in proc.stderr

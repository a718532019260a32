"""Inputs refused up front with one line (issue 18.7): montecarlo sizes, scenarios, keys."""

from __future__ import annotations

import math
from pathlib import Path

from p15035_autopilot.cli import montecarlo as mc_cli
from p15035_autopilot.cli.main import main
from p15035_autopilot.mavlink.link import load_signing_key, SigningKeyError
from p15035_autopilot.sim.scenarios import load_scenario, MAX_STEPS, ScenarioError
import pytest
from support.files import write_key

ROOT = Path(__file__).resolve().parents[1]
ROBUST = str(ROOT / 'config/scenarios/robust.yaml')


def _refused(capsys, argv) -> str:
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert 'Traceback' not in err
    return err.strip().splitlines()[-1]


def test_runs_beyond_memory_are_refused_before_any_run(tmp_path, capsys):
    line = _refused(capsys, ['montecarlo', '--scenario', ROBUST, '--runs', str(10 ** 12),
                             '--out', str(tmp_path / 'mc')])
    assert 'needs about' in line and 'of memory' in line and 'TB' in line
    assert not (tmp_path / 'mc').exists()  # refused before the folder was made


def test_the_footprint_grows_with_runs_steps_and_laws():
    small = mc_cli.footprint(200, 300, 5, 200)
    assert small[0] < 100e6 and small[1] < 10e6  # the shipped study: tens of MB
    assert mc_cli.footprint(10 ** 12, 300, 5, 1000)[0] > mc_cli.available_memory()
    assert mc_cli.footprint(400, 300, 5, 200)[1] == 2 * small[1]
    assert mc_cli.footprint(200, 600, 5, 200)[0] > small[0]


def test_runs_beyond_the_disk_are_refused(tmp_path, monkeypatch):
    monkeypatch.setattr(mc_cli.shutil, 'disk_usage', lambda p: type('U', (), {'free': 10**6}))
    with pytest.raises(OSError, match=r'writes about .*, 1 MB free; nothing written'):
        mc_cli.check_footprint(10 ** 5, 300, 5, 1000, tmp_path)


@pytest.mark.parametrize('text, message', [
    ('name: x\nplant:\n  noise_deg: .inf\n', 'plant.noise_deg: must be finite'),
    ('name: x\nplant:\n  gain_scale: {uniform: [0.5, .inf]}\n', 'must be finite'),
    ('name: x\nplant:\n  disturbance_deg: .nan\n', 'must be finite'),
    ('name: x\nx0: [0, 0, .inf, 0]\n', 'x0: must be finite'),
    ('name: x\ncontroller:\n  tau_s: .nan\n', 'tau_s must be finite'),
    (f'name: x\nsteps: {MAX_STEPS + 1}\n', f'steps must be an integer in [2, {MAX_STEPS}]'),
    ('name: x\nsteps: 1e9\n', 'steps must be an integer'),
    ('a: ' + '[' * 20000 + ']' * 20000 + '\n', 'nested too deeply'),
])
def test_bad_scenarios_are_refused_by_name(tmp_path, text, message):
    path = tmp_path / 's.yaml'
    path.write_text(text)
    with pytest.raises(ScenarioError, match=message.replace('[', r'\[')):
        load_scenario(path)


def test_no_rate_limit_stays_expressible(tmp_path):
    path = tmp_path / 's.yaml'
    path.write_text('name: x\nplant:\n  rate_limit_deg_s: .inf\n')
    assert load_scenario(path).plant['rate_limit_deg_s'] == math.inf


def test_unusable_out_paths_are_refused_in_one_line(tmp_path, capsys):
    a_file = tmp_path / 'file'
    a_file.write_text('x')
    for out, message in ((a_file, 'exists and is not a folder'),
                         (a_file / 'below', 'is not a folder')):
        line = _refused(capsys, ['montecarlo', '--scenario', ROBUST, '--runs', '3',
                                 '--out', str(out)])
        assert message in line, line


@pytest.mark.parametrize('key', [bytes(32), b'K' * 32, b'ab' * 16, (bytes(range(11)) * 3)[:32]])
def test_low_entropy_signing_keys_are_refused_without_leaking(tmp_path, key):
    path = write_key(tmp_path / 'key', key)
    with pytest.raises(SigningKeyError, match='low-entropy') as info:
        load_signing_key(str(path))
    assert key.hex() not in str(info.value)
    hex_path = tmp_path / 'hex'
    hex_path.write_text(key.hex())
    hex_path.chmod(0o600)
    with pytest.raises(SigningKeyError, match='low-entropy'):
        load_signing_key(str(hex_path))


def test_a_random_key_is_accepted(tmp_path):
    import secrets
    key = secrets.token_bytes(32)
    assert load_signing_key(str(write_key(tmp_path / 'key', key))) == key

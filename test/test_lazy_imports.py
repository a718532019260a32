"""The command line imports what a command uses: no optimiser, no plotting by default.

Each case runs in a fresh interpreter and reads ``sys.modules`` at the end (issue 19:
scipy.optimize cost every command 0.3 s through the parser, figures 0.7 s of a flight).
"""

import json
import subprocess
import sys

import pytest

HEAVY = ('scipy.optimize', 'matplotlib', 'p15035_autopilot.study.figures', 'scipy.signal',
         'dask', 'distributed')
NO_SCIPY = (*HEAVY, 'scipy', 'scipy.linalg')
"""Also scipy itself (0.2-0.4 s, scipy.linalg through its array-API layer) where nothing
solves a Riccati equation or a matrix exponential."""
PROBE = """
import json, sys
from p15035_autopilot.cli.main import main
try:
    rc = main(sys.argv[1:])
except SystemExit as exc:
    rc = exc.code
print(json.dumps({'rc': rc, 'modules': sorted(m for m in sys.modules if m.startswith(%r))}))
"""


def _imported(*argv: str) -> tuple[int, set]:
    res = subprocess.run([sys.executable, '-c', PROBE % (NO_SCIPY,), *argv],
                         capture_output=True, text=True, timeout=300)
    last = res.stdout.strip().splitlines()[-1]
    data = json.loads(last)
    return data['rc'], set(data['modules'])


def test_help_imports_no_optimiser_and_no_figures():
    rc, mods = _imported('--help')
    assert rc == 0
    assert not mods & set(NO_SCIPY), mods


@pytest.mark.parametrize('argv', [
    ('montecarlo', '--runs', str(10 ** 12), '--laws', 'pid'),
    ('montecarlo', '--runs', '0', '--laws', 'pid'),
    ('simulate', '--law', 'no-such-law'),
    ('tune', '--laws', 'pid', '--budget', '-3'),
    ('fly', '--law', 'pid', '--turbulence', 'hurricane'),
    ('fly', '--law', 'pid', '--duration-s', '-1'),
], ids=lambda a: '-'.join(a))
def test_refusals_import_no_scipy(argv, tmp_path):
    # An argument refused before any design: nothing heavy is imported for it.
    rc, mods = _imported(*argv, '--out', str(tmp_path / 'out'))
    assert rc not in (0, None)
    assert not mods & set(NO_SCIPY), mods
    assert not (tmp_path / 'out').exists()


def test_simulate_true_state_imports_no_scipy(tmp_path):
    # PID on the true state designs nothing: no Riccati solve, no scipy at all.
    rc, mods = _imported('simulate', '--law', 'pid', '--estimator', 'true', '--steps', '20',
                         '--out', str(tmp_path))
    assert rc == 0
    assert not mods & set(NO_SCIPY), mods


def test_simulate_imports_no_optimiser_and_no_figures(tmp_path):
    rc, mods = _imported('simulate', '--law', 'pid', '--steps', '20', '--out', str(tmp_path))
    assert rc == 0
    assert not mods & set(HEAVY), mods


def test_fly_without_figures_imports_no_optimiser_and_no_figures(tmp_path):
    pytest.importorskip('jsbsim', reason='the fly command flies JSBSim')
    rc, mods = _imported('fly', '--law', 'pid', '--duration-s', '2', '--out', str(tmp_path),
                         '--no-figures')
    assert rc == 0
    # The trim is Newton's method in the box (scipy.optimize only if it fails to settle).
    assert not mods & set(HEAVY), mods


FLY_PROBE = """
import json, sys
from p15035_autopilot.cli.main import main
rc = main(sys.argv[1:])
print(json.dumps({'rc': rc, 'modules': sorted(m for m in sys.modules if m.startswith(
    ('p15035_autopilot', 'msg_adapters', 'scipy', 'matplotlib', 'dask', 'pymavlink',
     'rclpy')))}))
"""


def test_fly_without_figures_imports_only_its_own_command(tmp_path):
    # Issue 19: fly's start-up is its imports. The parser of the named subcommand alone
    # (not the seven others and what they import at parse time), the flight, the prior's
    # model file and design, and of scipy only scipy.linalg (the Riccati solves).
    pytest.importorskip('jsbsim', reason='the fly command flies JSBSim')
    res = subprocess.run([sys.executable, '-c', FLY_PROBE, 'fly', '--law', 'pid',
                          '--duration-s', '2', '--out', str(tmp_path), '--no-figures'],
                         capture_output=True, text=True, timeout=300)
    data = json.loads(res.stdout.strip().splitlines()[-1])
    assert data['rc'] == 0
    mods = set(data['modules'])
    cli = {m for m in mods if m.startswith('p15035_autopilot.cli.')}
    assert cli == {'p15035_autopilot.cli.main', 'p15035_autopilot.cli.common',
                   'p15035_autopilot.cli.fly'}, cli
    study = {m for m in mods if m.startswith('p15035_autopilot.study.')}
    assert study <= {'p15035_autopilot.study.identify', 'p15035_autopilot.study.design'}, study
    outside = {m.split('.')[0] for m in mods} - {'p15035_autopilot', 'scipy'}
    assert not outside, outside
    assert not {m for m in mods if m.startswith(('p15035_autopilot.nodes',
                                                 'p15035_autopilot.mavlink',
                                                 'p15035_autopilot.sim.batch'))}
    scipy_parts = {m.split('.')[1] for m in mods if m.startswith('scipy.')
                   and not m.split('.')[1].startswith('_')}
    assert scipy_parts <= {'linalg', 'version'}, scipy_parts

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

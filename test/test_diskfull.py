"""A full disk: one line, exit 1, no traceback, no partial file under a final name (issue 18.5).

Each command writes into a folder that is a tiny tmpfs of its own (``unshare -m`` and
``mount -t tmpfs -o size=...``: a private mount namespace, so nothing else sees it).
A complete output that fitted before the disk filled may stay; a truncated one may not.
"""

from __future__ import annotations

from pathlib import Path
import sys

import pytest
from support.diskfull import can_mount_tmpfs, listing, run_on_tmpfs
from support.flight_logs import paper_form_log

pytestmark = pytest.mark.skipif(not can_mount_tmpfs(),
                                reason='needs root and unshare -m with tmpfs mounts')

P15035 = str(Path(sys.executable).parent / 'p15035')
ROOT = Path(__file__).resolve().parents[1]


def _one_clear_line(result) -> str:
    err = result.stderr.strip()
    assert result.returncode == 1, (result.returncode, result.stderr)
    assert 'Traceback' not in result.stderr and len(err.splitlines()) == 1, err
    assert 'no space left' in err
    return err


def _csv_log(path: Path) -> Path:
    t, phi, psi, u, _, _ = paper_form_log()
    lines = ['k,t,phi,psi,dD'] + [','.join([str(k)] + [repr(float(v)) for v in row])
                                  for k, row in enumerate(zip(t, phi, psi, u))]
    path.write_text('\n'.join(lines) + '\n')
    return path


@pytest.mark.parametrize('size, fill', [('8k', 0), ('100k', 40_000)])
def test_identify_on_a_full_disk(tmp_path, size, fill):
    """``fill``: bytes taken first, so the figure (about 78 kB) does not fit in 100k."""
    log = _csv_log(tmp_path / 'trajectory.csv')
    disk = tmp_path / 'disk'
    result = run_on_tmpfs([P15035, 'identify', '--log', str(log), '--out',
                           str(disk / 'model.yaml')], disk, size, fill=fill)
    _one_clear_line(result)
    left = listing(result.stdout)
    left.pop('filler', None)
    assert not any(name.startswith('.tmp-') for name in left), left
    # What is there is whole (a model.yaml written before the figure filled the disk).
    assert 'model.yaml' not in left or left['model.yaml'] > 1000
    assert 'model.png' not in left or left['model.png'] > 10_000


def test_montecarlo_too_large_for_the_disk_is_refused_before_any_run(tmp_path):
    disk = tmp_path / 'disk'
    result = run_on_tmpfs([P15035, 'montecarlo', '--scenario',
                           str(ROOT / 'config/scenarios/robust.yaml'), '--runs', '300',
                           '--laws', 'dsmc,pid', '--out', str(disk / 'mc')], disk, '8k')
    err = _one_clear_line(result)  # the machine's state, not a bad argument: exit 1
    assert 'writes about' in err and 'free' in err and 'nothing written' in err, err
    assert listing(result.stdout) == {}


def test_montecarlo_whose_figures_fill_the_disk(tmp_path):
    """The estimate passes (10 runs), the figures (tens of kB each) do not fit in 100k."""
    disk = tmp_path / 'disk'
    result = run_on_tmpfs([P15035, 'montecarlo', '--scenario',
                           str(ROOT / 'config/scenarios/robust.yaml'), '--runs', '10',
                           '--laws', 'dsmc,pid', '--figures', '--out', str(disk / 'mc')],
                          disk, '100k', fill=40_000)
    _one_clear_line(result)
    left = listing(result.stdout)
    left.pop('filler', None)
    assert not any('.tmp-' in name for name in left), left
    # what is there is whole: runs.csv, if written before the figures, has its 20 rows
    assert set(left) <= {'mc/runs.csv', 'mc/summary.md', 'mc/boxplots.png', 'mc/pareto.png'}
    assert 'mc/runs.csv' not in left or left['mc/runs.csv'] > 1000

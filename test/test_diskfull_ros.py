"""The main job on a full disk: one line, exit 1, no traceback, no partial output (18.5).

The output folder is a tiny tmpfs in a private mount namespace, the run in a private
network namespace (both made here with ``unshare -m -n``). Domain 91.
"""

from __future__ import annotations

from pathlib import Path
import sys

import pytest
from support.diskfull import can_mount_tmpfs, listing, run_on_tmpfs

pytestmark = [pytest.mark.ros, pytest.mark.slow,
              pytest.mark.skipif(not can_mount_tmpfs(),
                                 reason='needs root and unshare -m with tmpfs mounts')]
pytest.importorskip('rclpy', reason='rclpy (ros-rclpy) not installed')


@pytest.mark.parametrize('size', ['8k', '100k'])
def test_the_main_job_on_a_full_disk(tmp_path, size):
    disk = tmp_path / 'disk'
    result = run_on_tmpfs([sys.executable, '-m', 'p15035_autopilot.cli.closed_loop', '--out',
                           str(disk / 'out'), '--steps', '50', '--domain-id', '91',
                           '--timeout', '60'], disk, size, network=True, timeout_s=180)
    err = result.stderr.strip().splitlines()
    assert result.returncode == 1, result.stdout[-2000:] + result.stderr[-2000:]
    assert 'Traceback' not in result.stderr and len(err) == 1, result.stderr[-2000:]
    assert 'full' in err[0] or 'no space left' in err[0], err[0]
    left = listing(result.stdout)
    assert not any(Path(name).name.startswith('.tmp-') for name in left), left
    assert not any(name.endswith(('.png', 'metrics.json')) for name in left), left

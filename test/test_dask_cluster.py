"""p15035 montecarlo on a real Dask cluster: ``dask scheduler`` and two ``dask worker``s.

Loopback only (run it in a private network namespace, as the other socket tests). The
cluster's processes are started here, outside the study, as a user would, and killed by
PID at the end.
"""

import os
from pathlib import Path
import shutil
import signal
import subprocess
import sys
import time

import pytest

pytest.importorskip('distributed', reason='dask.distributed runs the chunks')
ROOT = Path(__file__).resolve().parents[1]
ROBUST = ROOT / 'config' / 'scenarios' / 'robust.yaml'
DASK = Path(sys.executable).with_name('dask')
ENV = {**os.environ, 'OPENBLAS_NUM_THREADS': '1'}


def _wait(predicate, timeout_s: float) -> bool:
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(0.1)
    return False


@pytest.fixture
def cluster(tmp_path):
    """(address, [worker processes]) of a scheduler and two 1-thread workers (no nanny)."""
    if not DASK.exists():
        pytest.skip('the dask command line is not installed')
    info = tmp_path / 'scheduler.json'
    procs = [subprocess.Popen([str(DASK), 'scheduler', '--host', '127.0.0.1', '--port', '0',
                               '--no-dashboard', '--scheduler-file', str(info)],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=ENV)]
    try:
        assert _wait(info.exists, 60), 'dask scheduler did not start'
        import json
        assert _wait(lambda: json.loads(info.read_text() or '{}').get('address'), 10)
        address = json.loads(info.read_text())['address']
        workers = [subprocess.Popen([str(DASK), 'worker', address, '--nthreads', '1',
                                     '--no-nanny', '--no-dashboard'],
                                    stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                    env=ENV) for _ in range(2)]
        procs += workers
        from distributed import Client
        with Client(address, timeout='10s') as client:
            assert _wait(lambda: len(client.nthreads()) == 2, 60), 'workers did not join'
        yield address, workers
    finally:
        for p in reversed(procs):
            if p.poll() is None:
                p.kill()
            p.wait(timeout=30)


def _study(out: Path, *extra: str, runs: int = 23, chunk: int = 4):
    return subprocess.Popen([sys.executable, '-m', 'p15035_autopilot.cli.main', 'montecarlo',
                             '--scenario', str(ROBUST), '--runs', str(runs), '--laws',
                             'dsmc-de,pid', '--seed', '4242', '--chunk-runs', str(chunk),
                             '--out', str(out), *extra],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _finish(proc, timeout_s: float = 300):
    out, err = proc.communicate(timeout=timeout_s)
    return proc.returncode, out, err


def test_external_cluster_gives_the_same_bytes_even_after_a_worker_dies(tmp_path, cluster):
    address, workers = cluster
    rc, _, err = _finish(_study(tmp_path / 'here'))
    assert rc == 0, err
    here = (tmp_path / 'here' / 'runs.csv').read_bytes()
    rc, _, err = _finish(_study(tmp_path / 'dask', '--scheduler', address))
    assert rc == 0, err
    assert (tmp_path / 'dask' / 'runs.csv').read_bytes() == here
    # One worker killed while a longer study runs: its chunks run again on the other.
    rc, _, err = _finish(_study(tmp_path / 'long-here', runs=400, chunk=8))
    assert rc == 0, err
    proc = _study(tmp_path / 'long', '--scheduler', address, runs=400, chunk=8)
    time.sleep(3.0)
    workers[0].send_signal(signal.SIGKILL)
    rc, _, err = _finish(proc)
    assert rc == 0, err
    assert ((tmp_path / 'long' / 'runs.csv').read_bytes()
            == (tmp_path / 'long-here' / 'runs.csv').read_bytes())


def test_cluster_lost_is_one_line_exit_1_and_no_partial_file(tmp_path, cluster):
    address, workers = cluster
    out = tmp_path / 'lost'
    proc = _study(out, '--scheduler', address, runs=2000, chunk=8)
    assert _wait(lambda: out.exists() and any(out.glob('.runs.csv.*')), 120)
    for w in workers:
        w.send_signal(signal.SIGKILL)
    rc, stdout, err = _finish(proc, timeout_s=120)
    assert rc == 1
    lines = err.strip().splitlines()
    assert len(lines) == 1 and 'Dask cluster was lost' in lines[0], err
    assert 'Traceback' not in err
    assert sorted(p.name for p in out.iterdir()) == []      # no runs.csv, no partial file


def test_dask_command_is_where_the_docs_say():
    assert shutil.which('dask', path=str(DASK.parent)) == str(DASK)

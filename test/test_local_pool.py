"""Local worker processes of a study, and the speed paths that must not change a number.

- ``ordered_map``: results in submission order, a unit's own error raised as itself, a
  worker that dies reported (BrokenProcessPool), no worker left once it returns;
- ``p15035 montecarlo --jobs 1`` and ``--jobs 2`` write the same runs.csv bytes, and a
  worker killed mid-study is one line, exit 1, no runs.csv;
- the blocked metrics equal the whole batch's to the last bit; the scaled output noise
  equals the gathered blocks times sigma; the malloc thresholds are taken by glibc.
"""

import os
from pathlib import Path
import signal
import subprocess
import sys
import time

import numpy as np
from p15035_autopilot.model import draws
from p15035_autopilot.sim import metrics
from p15035_autopilot.study.local_pool import ObjectivePool, ordered_map
from p15035_autopilot.system.allocator import keep_freed_memory
import pytest

ROOT = Path(__file__).resolve().parents[1]
ROBUST = ROOT / 'config' / 'scenarios' / 'robust.yaml'


def _square_after(x: int, delay_s: float) -> tuple[int, int]:
    time.sleep(delay_s)
    return x * x, os.getpid()


def _fail(x: int) -> int:
    if x == 3:
        raise KeyError('unit 3')
    return x


def _die(x: int) -> int:
    if x == 2:
        os._exit(7)
    return x


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


def test_results_in_order_from_several_processes():
    # Early units sleep longest: they finish last, yet come out first.
    args = [(i, 0.2 if i < 2 else 0.0) for i in range(8)]
    out = list(ordered_map(_square_after, args, jobs=2))
    assert [v for v, _ in out] == [i * i for i in range(8)]
    pids = {p for _, p in out}
    assert len(pids) == 2 and os.getpid() not in pids
    # Every worker has exited when the generator is done.
    deadline = time.monotonic() + 5.0
    while any(_alive(p) for p in pids) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not any(_alive(p) for p in pids)


def test_unit_error_is_raised_as_itself():
    with pytest.raises(KeyError, match='unit 3'):
        list(ordered_map(_fail, [(i,) for i in range(6)], jobs=2))


def test_dead_worker_is_reported():
    from concurrent.futures.process import BrokenProcessPool
    with pytest.raises(BrokenProcessPool):
        list(ordered_map(_die, [(i,) for i in range(6)], jobs=2))


def test_bad_jobs_refused():
    with pytest.raises(ValueError, match='jobs >= 1'):
        list(ordered_map(_fail, [(1,)], jobs=0))


class _Quadratic:
    """An objective that counts its calls where it runs (here, or in a worker)."""

    def __init__(self):
        self.calls = 0

    def __call__(self, x):
        self.calls += 1
        return float(np.sum((np.asarray(x) - 0.3) ** 2)), os.getpid()


class _Wrapper:
    def __init__(self, f, args=()):
        self.f, self.args = f, args

    def __call__(self, x):
        return self.f(x, *self.args)


def test_objective_pool_evaluates_on_workers_in_order():
    objective = _Quadratic()
    points = [np.full(3, v) for v in np.linspace(0, 1, 9)]
    with ObjectivePool(objective, 2) as pool:
        out = pool(_Wrapper(objective), points)
        # Another function (or the objective with extra arguments) is mapped here.
        here = pool(_Wrapper(lambda x: (0.0, os.getpid())), points[:2])
    assert [v for v, _ in out] == [objective(p)[0] for p in points]
    assert os.getpid() not in {pid for _, pid in out}
    assert {pid for _, pid in here} == {os.getpid()}
    assert objective.calls == len(points)          # only the checks above ran here


@pytest.mark.slow
def test_tune_same_result_whatever_the_jobs(tmp_path):
    files = {}
    for jobs in (1, 2):
        res = subprocess.run(
            [sys.executable, '-m', 'p15035_autopilot.cli.main', 'tune', '--scenario',
             str(ROBUST), '--laws', 'pid', '--budget', '12', '--train-runs', '16',
             '--jobs', str(jobs), '--out', str(tmp_path / f'j{jobs}')],
            capture_output=True, text=True, timeout=300)
        assert res.returncode == 0, res.stderr
        files[jobs] = (tmp_path / f'j{jobs}' / 'pid.yaml').read_bytes()
    assert files[1] == files[2]


def _montecarlo(out: Path, *extra: str, **kw) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, '-m', 'p15035_autopilot.cli.main', 'montecarlo', '--scenario',
         str(ROBUST), '--laws', 'dsmc-de,pid', '--seed', '4242', '--out', str(out), *extra],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)


@pytest.mark.slow
def test_runs_csv_identical_whatever_the_jobs(tmp_path):
    out = {}
    for jobs in (1, 2):
        proc = _montecarlo(tmp_path / f'j{jobs}', '--runs', '300', '--chunk-runs', '40',
                           '--jobs', str(jobs))
        _, err = proc.communicate(timeout=300)
        assert proc.returncode == 0, err
        out[jobs] = (tmp_path / f'j{jobs}' / 'runs.csv').read_bytes()
    assert out[1] == out[2]
    assert len(out[1].splitlines()) == 1 + 300 * 2


@pytest.mark.slow
def test_killed_worker_is_one_line_exit_1_and_no_runs_csv(tmp_path):
    out = tmp_path / 'killed'
    proc = _montecarlo(out, '--runs', '400000', '--jobs', '2')
    try:
        children = []
        deadline = time.monotonic() + 60.0
        while not children and time.monotonic() < deadline:
            children = _children(proc.pid)
            time.sleep(0.1)
        assert children, 'no worker process started'
        time.sleep(0.5)
        os.kill(children[0], signal.SIGKILL)
        _, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 1, err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and 'worker process died' in lines[0], err
    assert not (out / 'runs.csv').exists()
    assert not list(out.glob('.runs.csv.*'))
    for pid in children:
        assert not _alive(pid) or _zombie(pid)


@pytest.mark.slow
def test_workers_die_with_a_killed_parent(tmp_path):
    proc = _montecarlo(tmp_path / 'orphans', '--runs', '400000', '--jobs', '2')
    try:
        children = []
        deadline = time.monotonic() + 60.0
        while len(children) < 2 and time.monotonic() < deadline:
            children = _children(proc.pid)
            time.sleep(0.1)
        assert children, 'no worker process started'
        proc.kill()                       # SIGKILL: the parent cannot stop them itself
        proc.wait(timeout=30)
        deadline = time.monotonic() + 10.0
        while any(_alive(p) and not _zombie(p) for p in children) and (
                time.monotonic() < deadline):
            time.sleep(0.1)
        assert not any(_alive(p) and not _zombie(p) for p in children)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()


def _children(pid: int) -> list[int]:
    try:
        text = Path(f'/proc/{pid}/task/{pid}/children').read_text()
    except OSError:
        return []
    return [int(v) for v in text.split()]


def _zombie(pid: int) -> bool:
    try:
        return Path(f'/proc/{pid}/stat').read_text().split(')')[-1].split()[0] == 'Z'
    except OSError:
        return False


def test_blocked_metrics_equal_the_whole_batch(monkeypatch):
    rng = np.random.default_rng(19)
    runs, steps = 700, 120
    t = np.arange(steps) * 0.2
    r = np.where(t > 0, 10.0, 0.0)
    # Time-major records, handed over as (runs, steps) views, as the batch simulator does.
    phi = (10.0 * (1 - np.exp(-t / rng.uniform(0.5, 4, runs)[:, None]))
           + rng.normal(0, 0.3, (runs, steps))).T.copy().T
    phi[5, 50:] = np.inf                                       # a diverged run
    dD = np.clip(rng.normal(0, 5, (runs, steps)), -8, 8).T.copy().T
    demanded = (dD + rng.normal(0, 1, (runs, steps)) * (rng.random((runs, steps)) < 0.1))
    s = rng.normal(0, 1, (runs, steps)).T.copy().T
    monkeypatch.setattr(metrics, 'BLOCK_RUNS', 64)
    blocked = metrics.evaluate(t, phi, r, dD, demanded, 0.2, s=s)
    monkeypatch.setattr(metrics, 'BLOCK_RUNS', 10 ** 9)
    whole = metrics.evaluate(t, phi, r, dD, demanded, 0.2, s=s)
    assert blocked.keys() == whole.keys()
    for name in whole:
        assert blocked[name].dtype == whole[name].dtype, name
        assert np.array_equal(blocked[name], whole[name], equal_nan=True), name
    assert not whole['bounded'][5] and np.all(whole['bounded'][:5])


@pytest.mark.parametrize('start, runs', [(0, 256), (98304, 1696), (5, 300), (127, 2)])
def test_scaled_noise_equals_the_gathered_blocks(start, runs):
    sigma = np.random.default_rng(runs).uniform(0.1, 2.0, runs)
    gathered = draws.gather(lambda b: draws.noise(15035, b, 40), start, runs)
    assert np.array_equal(draws.scaled_noise(15035, start, runs, 40, sigma), sigma * gathered)


def test_malloc_thresholds_taken_on_glibc():
    import platform
    if platform.libc_ver()[0] != 'glibc':
        pytest.skip('mallopt thresholds are a glibc feature')
    assert keep_freed_memory() is True

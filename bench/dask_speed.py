"""One process against a real Dask cluster (``dask scheduler`` + two 1-thread workers).

    .venv/bin/python bench/dask_speed.py [--runs 1000000] [--law pid] [--repeat 1]

Starts a scheduler and two ``dask worker --nthreads 1`` processes on 127.0.0.1 (run it
in a private network namespace on a shared machine: ``unshare -n sh -c 'ip link set lo
up && exec .venv/bin/python bench/dask_speed.py'``), runs the same ``p15035 montecarlo``
in one process (``--jobs 1``) and with ``--scheduler``, alternately, prints both wall
times, the speed-up, the CPU time of each process tree (the study, the scheduler, each
worker with its nanny), the load and whether runs.csv is byte-identical, and kills the
cluster. The scheduler and workers are started with the settings docs/study.md gives
(:data:`~p15035_autopilot.study.montecarlo.QUIET_DASK` as environment variables; ``--plain``:
without them). Target (issue 19): the cluster >= 1.6x faster when the machine is otherwise
idle.
"""

from __future__ import annotations

import argparse
import filecmp
import json
import os
from pathlib import Path
import subprocess
import sys
import tempfile
import time

ROOT = Path(__file__).resolve().parents[1]
ENV = {**os.environ, 'OPENBLAS_NUM_THREADS': '1'}
DASK = Path(sys.executable).with_name('dask')


def dask_environment() -> dict:
    """QUIET_DASK as the environment variables of ``dask scheduler`` / ``dask worker``."""
    from p15035_autopilot.study.montecarlo import QUIET_DASK
    return {'DASK_' + k.upper().replace('.', '__').replace('-', '_'): str(v)
            for k, v in QUIET_DASK.items()}


def _tree_cpu(pid: int) -> float:
    """CPU [s] of a process and its descendants (from /proc)."""
    children: dict[int, list[int]] = {}
    stats = {}
    for d in os.listdir('/proc'):
        if d.isdigit():
            try:
                f = Path(f'/proc/{d}/stat').read_text().rsplit(')', 1)[1].split()
            except OSError:
                continue
            children.setdefault(int(f[1]), []).append(int(d))
            stats[int(d)] = (int(f[11]) + int(f[12])) / os.sysconf('SC_CLK_TCK')
    todo, total = [pid], 0.0
    while todo:
        p = todo.pop()
        total += stats.get(p, 0.0)
        todo += children.get(p, [])
    return total


def _study(out: Path, runs: int, law: str, *extra: str) -> tuple[float, float]:
    """Return the wall and CPU time [s] of one study (its own process tree)."""
    import resource
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run([sys.executable, '-m', 'p15035_autopilot.cli.main', 'montecarlo',
                    '--scenario', 'config/scenarios/robust.yaml', '--runs', str(runs),
                    '--params', 'config/tuned/robust', '--laws', law, '--out', str(out),
                    *extra], cwd=ROOT, env=ENV, check=True, stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument('--runs', type=int, default=1_000_000)
    p.add_argument('--law', default='pid')
    p.add_argument('--repeat', type=int, default=1)
    p.add_argument('--plain', action='store_true',
                   help='start the cluster without the settings of docs/study.md')
    args = p.parse_args()
    cluster_env = ENV if args.plain else {**ENV, **dask_environment()}
    procs = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        info = tmp / 'scheduler.json'
        try:
            procs.append(subprocess.Popen(
                [str(DASK), 'scheduler', '--host', '127.0.0.1', '--port', '0',
                 '--no-dashboard', '--scheduler-file', str(info)], env=cluster_env,
                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
            while not (info.exists() and info.read_text().strip()):
                time.sleep(0.2)
            address = json.loads(info.read_text())['address']
            procs += [subprocess.Popen([str(DASK), 'worker', address, '--nthreads', '1',
                                        '--no-dashboard'], env=cluster_env,
                                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
                      for _ in range(2)]
            from distributed import Client
            with Client(address, timeout='30s') as client:
                while len(client.nthreads()) < 2:
                    time.sleep(0.2)
            times: dict[str, list] = {'one process': [], 'scheduler + 2 workers': []}
            cpu: dict[str, list] = {'one process': [], 'scheduler + 2 workers': []}
            loads = [os.getloadavg()]
            same = True
            for i in range(args.repeat):
                wall, c = _study(tmp / f'here{i}', args.runs, args.law, '--jobs', '1')
                times['one process'].append(wall)
                cpu['one process'].append(f'{c:.1f}')
                loads.append(os.getloadavg())
                c0 = [_tree_cpu(q.pid) for q in procs]
                wall, c = _study(tmp / f'dask{i}', args.runs, args.law, '--scheduler', address)
                c1 = [_tree_cpu(q.pid) for q in procs]
                times['scheduler + 2 workers'].append(wall)
                cpu['scheduler + 2 workers'].append(
                    f'study {c:.1f} + scheduler {c1[0] - c0[0]:.1f} + workers '
                    + ' + '.join(f'{b - a:.1f}' for a, b in zip(c0[1:], c1[1:])))
                loads.append(os.getloadavg())
                same &= filecmp.cmp(tmp / f'here{i}' / 'runs.csv', tmp / f'dask{i}' / 'runs.csv',
                                    shallow=False)
                print(f'repeat {i}: one process {times["one process"][-1]:.1f} s wall '
                      f'({cpu["one process"][-1]} s CPU), cluster '
                      f'{times["scheduler + 2 workers"][-1]:.1f} s wall (CPU [s]: '
                      f'{cpu["scheduler + 2 workers"][-1]})', flush=True)
        finally:
            for proc in reversed(procs):
                proc.kill()
                proc.wait(timeout=30)
    one, two = min(times['one process']), min(times['scheduler + 2 workers'])
    print(f'{args.runs} runs, law {args.law}: one process {one:.1f} s, scheduler + 2 '
          f'one-thread workers {two:.1f} s, speed-up {one / two:.2f}x (target >= 1.6 when '
          f'idle; cluster {"plain" if args.plain else "as docs/study.md"}); runs.csv '
          f'byte-identical: {same}; load (1/5/15 min) from '
          f'{"/".join(f"{v:.1f}" for v in loads[0])} to '
          f'{"/".join(f"{v:.1f}" for v in loads[-1])}')


if __name__ == '__main__':
    main()

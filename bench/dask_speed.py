"""One process against a real Dask cluster (``dask scheduler`` + two 1-thread workers).

    .venv/bin/python bench/dask_speed.py [--runs 1000000] [--law pid] [--repeat 1]

Starts a scheduler and two ``dask worker --nthreads 1`` processes on 127.0.0.1 (run it
in a private network namespace on a shared machine: ``unshare -n sh -c 'ip link set lo
up && exec .venv/bin/python bench/dask_speed.py'``), runs the same ``p15035 montecarlo``
in one process (``--jobs 1``) and with ``--scheduler``, alternately, prints both wall
times, the speed-up, the load and whether runs.csv is byte-identical, and kills the
cluster. Target (issue 19): the cluster >= 1.6x faster when the machine is otherwise idle.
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


def _study(out: Path, runs: int, law: str, *extra: str) -> float:
    t0 = time.perf_counter()
    subprocess.run([sys.executable, '-m', 'p15035_autopilot.cli.main', 'montecarlo',
                    '--scenario', 'config/scenarios/robust.yaml', '--runs', str(runs),
                    '--params', 'config/tuned/robust', '--laws', law, '--out', str(out),
                    *extra], cwd=ROOT, env=ENV, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument('--runs', type=int, default=1_000_000)
    p.add_argument('--law', default='pid')
    p.add_argument('--repeat', type=int, default=1)
    args = p.parse_args()
    procs = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        info = tmp / 'scheduler.json'
        try:
            procs.append(subprocess.Popen(
                [str(DASK), 'scheduler', '--host', '127.0.0.1', '--port', '0',
                 '--no-dashboard', '--scheduler-file', str(info)], env=ENV,
                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
            while not (info.exists() and info.read_text().strip()):
                time.sleep(0.2)
            address = json.loads(info.read_text())['address']
            procs += [subprocess.Popen([str(DASK), 'worker', address, '--nthreads', '1',
                                        '--no-dashboard'], env=ENV,
                                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
                      for _ in range(2)]
            from distributed import Client
            with Client(address, timeout='30s') as client:
                while len(client.nthreads()) < 2:
                    time.sleep(0.2)
            times: dict[str, list] = {'one process': [], 'scheduler + 2 workers': []}
            loads = [os.getloadavg()]
            same = True
            for i in range(args.repeat):
                times['one process'].append(_study(tmp / f'here{i}', args.runs, args.law,
                                                   '--jobs', '1'))
                loads.append(os.getloadavg())
                times['scheduler + 2 workers'].append(
                    _study(tmp / f'dask{i}', args.runs, args.law, '--scheduler', address))
                loads.append(os.getloadavg())
                same &= filecmp.cmp(tmp / f'here{i}' / 'runs.csv', tmp / f'dask{i}' / 'runs.csv',
                                    shallow=False)
                print(f'repeat {i}: one process {times["one process"][-1]:.1f} s, '
                      f'cluster {times["scheduler + 2 workers"][-1]:.1f} s', flush=True)
        finally:
            for proc in reversed(procs):
                proc.kill()
                proc.wait(timeout=30)
    one, two = min(times['one process']), min(times['scheduler + 2 workers'])
    print(f'{args.runs} runs, law {args.law}: one process {one:.1f} s, scheduler + 2 '
          f'one-thread workers {two:.1f} s, speed-up {one / two:.2f}x (target >= 1.6 when '
          f'idle); runs.csv byte-identical: {same}; load (1/5/15 min) from '
          f'{"/".join(f"{v:.1f}" for v in loads[0])} to '
          f'{"/".join(f"{v:.1f}" for v in loads[-1])}')


if __name__ == '__main__':
    main()

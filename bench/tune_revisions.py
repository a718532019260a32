"""Wall time of ``p15035 tune`` on this checkout against another revision, alternated.

    .venv/bin/python bench/tune_revisions.py --other /work/scratch/rev-6df1f34
                                             [--laws pid,dsmc-hold] [--budget 100]
                                             [--repeat 2]

The other revision is a ``git worktree add`` outside this tree (for instance of
6df1f34, the revision issue 19 measured); each run is ``python -m p15035_autopilot.cli.main
tune ...`` with PYTHONPATH and the working directory set to that tree, in the same
virtualenv. Runs alternate (this, other, this, other, ...) so that both see the same
load; the median of each and the ratio are printed with the load. Target (issue 19):
this checkout at most half the other's wall time.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
import resource
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = Path(__file__).resolve().parents[1]


def _run(tree: Path, laws: str, budget: int, extra: tuple = ()) -> tuple[float, float]:
    """Return (wall, CPU) seconds of one tune command (CPU: user + system of the child)."""
    env = {**os.environ, 'PYTHONPATH': str(tree), 'OPENBLAS_NUM_THREADS': '1'}
    # Before the layout commit (7207d2f) the command line was one module.
    cli = ('p15035_autopilot.cli.main' if (tree / 'p15035_autopilot' / 'cli' / 'main.py').exists()
           else 'p15035_autopilot.cli')
    with tempfile.TemporaryDirectory() as tmp:
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        subprocess.run([sys.executable, '-m', cli, 'tune', '--scenario',
                        'config/scenarios/robust.yaml', '--laws', laws, '--budget', str(budget),
                        '--out', tmp, *extra], cwd=tree, env=env, check=True,
                       stdout=subprocess.DEVNULL)
        wall = time.perf_counter() - t0
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument('--other', type=Path, required=True, help='worktree of the other revision')
    p.add_argument('--laws', default='pid,dsmc-hold')
    p.add_argument('--budget', type=int, default=100)
    p.add_argument('--repeat', type=int, default=2)
    p.add_argument('--jobs', type=int, default=None,
                   help="this checkout's tune --jobs (default: the command's, the CPUs)")
    args = p.parse_args()
    extra = () if args.jobs is None else ('--jobs', str(args.jobs))
    times: dict[str, list] = {'this': [], 'other': []}
    cpu: dict[str, list] = {'this': [], 'other': []}
    loads = [os.getloadavg()[0]]
    for _ in range(args.repeat):
        for name, tree in (('this', ROOT), ('other', args.other.resolve())):
            wall, used = _run(tree, args.laws, args.budget, extra if name == 'this' else ())
            times[name].append(wall)
            cpu[name].append(used)
            loads.append(os.getloadavg()[0])
            print(f'{name:5s} {wall:7.1f} s wall, {used:6.1f} s CPU  (load {loads[-1]:.1f})',
                  flush=True)
    this, other = statistics.median(times['this']), statistics.median(times['other'])
    c_this, c_other = statistics.median(cpu['this']), statistics.median(cpu['other'])
    print(f'p15035 tune --laws {args.laws} --budget {args.budget} (this checkout --jobs '
          f'{args.jobs or "default"} on {os.cpu_count()} CPUs; medians of {args.repeat}): '
          f'this checkout {this:.1f} s wall / {c_this:.1f} s CPU, {args.other.name} '
          f'{other:.1f} s / {c_other:.1f} s; ratio wall {this / other:.2f}, CPU '
          f'{c_this / c_other:.2f} (target <= 0.5); load 1-min '
          f'{min(loads):.1f}-{max(loads):.1f}')


if __name__ == '__main__':
    main()

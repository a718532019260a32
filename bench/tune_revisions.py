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
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = Path(__file__).resolve().parents[1]


def _run(tree: Path, laws: str, budget: int) -> float:
    env = {**os.environ, 'PYTHONPATH': str(tree), 'OPENBLAS_NUM_THREADS': '1'}
    # Before the layout commit (7207d2f) the command line was one module.
    cli = ('p15035_autopilot.cli.main' if (tree / 'p15035_autopilot' / 'cli' / 'main.py').exists()
           else 'p15035_autopilot.cli')
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        subprocess.run([sys.executable, '-m', cli, 'tune', '--scenario',
                        'config/scenarios/robust.yaml', '--laws', laws, '--budget', str(budget),
                        '--out', tmp], cwd=tree, env=env, check=True,
                       stdout=subprocess.DEVNULL)
        return time.perf_counter() - t0


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument('--other', type=Path, required=True, help='worktree of the other revision')
    p.add_argument('--laws', default='pid,dsmc-hold')
    p.add_argument('--budget', type=int, default=100)
    p.add_argument('--repeat', type=int, default=2)
    args = p.parse_args()
    times: dict[str, list] = {'this': [], 'other': []}
    loads = [os.getloadavg()[0]]
    for _ in range(args.repeat):
        for name, tree in (('this', ROOT), ('other', args.other.resolve())):
            times[name].append(_run(tree, args.laws, args.budget))
            loads.append(os.getloadavg()[0])
            print(f'{name:5s} {times[name][-1]:7.1f} s  (load {loads[-1]:.1f})', flush=True)
    this, other = statistics.median(times['this']), statistics.median(times['other'])
    print(f'p15035 tune --laws {args.laws} --budget {args.budget}: this checkout '
          f'{this:.1f} s, {args.other.name} {other:.1f} s (medians of {args.repeat}); '
          f'ratio {this / other:.2f} (target <= 0.5: '
          f'{"meets" if this / other <= 0.5 else "misses"}); load 1-min '
          f'{min(loads):.1f}-{max(loads):.1f}')


if __name__ == '__main__':
    main()

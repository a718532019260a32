"""``p15035 montecarlo`` in one process on this checkout and on another revision, alternated.

    .venv/bin/python bench/montecarlo_revisions.py --other /tmp/base [--runs 100000]
                                                   [--laws pid] [--repeat 2]

The other revision is a ``git worktree add`` outside this tree (e.g. of 0642345, where
this round of issue 19 started); each run is ``python -m p15035_autopilot.cli.main
montecarlo`` on the robust scenario with the shipped tuned parameters, with PYTHONPATH and
the working directory set to that tree, in the same virtualenv, this checkout with
``--jobs 1`` (one process, as the other). Runs alternate so that both see the same load;
the medians of wall, CPU (user + system) and minor page faults are printed with their
ratios, the load, and whether the two runs.csv are byte-identical.
"""

from __future__ import annotations

import argparse
import filecmp
import os
from pathlib import Path
import resource
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = Path(__file__).resolve().parents[1]


def _run(tree: Path, runs: int, laws: str, out: Path, jobs: int | None
         ) -> tuple[float, float, int]:
    """Return (wall, CPU, minor faults) of one study in a child process."""
    env = {**os.environ, 'PYTHONPATH': str(tree), 'OPENBLAS_NUM_THREADS': '1'}
    cmd = [sys.executable, '-m', 'p15035_autopilot.cli.main', 'montecarlo', '--scenario',
           'config/scenarios/robust.yaml', '--runs', str(runs), '--params',
           'config/tuned/robust', '--laws', laws, '--out', str(out)]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run(cmd + (['--jobs', str(jobs)] if jobs else []), cwd=tree, env=env, check=True,
                   stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, after.ru_minflt - before.ru_minflt


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument('--other', type=Path, required=True, help='worktree of the other revision')
    p.add_argument('--runs', type=int, default=100_000)
    p.add_argument('--laws', default='pid')
    p.add_argument('--repeat', type=int, default=2)
    p.add_argument('--jobs', type=int, default=None,
                   help='--jobs N for both revisions (default: --jobs 1 here only, for a '
                   'revision without the option)')
    args = p.parse_args()
    res: dict[str, list] = {'this': [], 'other': []}
    loads = [os.getloadavg()[0]]
    same = True
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(args.repeat):
            for name, tree in (('this', ROOT), ('other', args.other.resolve())):
                out = Path(tmp) / f'{name}{i}'
                jobs = args.jobs or (1 if name == 'this' else None)
                res[name].append(_run(tree, args.runs, args.laws, out, jobs))
                loads.append(os.getloadavg()[0])
                w, c, f = res[name][-1]
                print(f'{name:5s} {w:7.1f} s wall, {c:6.1f} s CPU, {f:8d} minor faults '
                      f'(load {loads[-1]:.1f})', flush=True)
            same &= filecmp.cmp(Path(tmp) / f'this{i}' / 'runs.csv',
                                Path(tmp) / f'other{i}' / 'runs.csv', shallow=False)
    med = {k: [statistics.median(v[j] for v in res[k]) for j in range(3)] for k in res}
    (tw, tc, tf), (ow, oc, of) = med['this'], med['other']
    print(f'p15035 montecarlo --runs {args.runs} --laws {args.laws}, one process (medians of '
          f'{args.repeat}): this checkout {tw:.1f} s wall / {tc:.1f} s CPU / {tf} faults, '
          f'{args.other.name} {ow:.1f} s / {oc:.1f} s / {of} faults; ratio wall '
          f'{tw / ow:.2f}, CPU {tc / oc:.2f}; runs.csv byte-identical: {same}; load 1-min '
          f'{min(loads):.1f}-{max(loads):.1f}')


if __name__ == '__main__':
    main()

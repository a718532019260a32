"""(i) Monte Carlo cost as the study grows, and in-process against 2 Dask workers.

    .venv/bin/python bench/montecarlo_scale.py [--runs 1000,10000,100000,1000000]
                                               [--dask-runs 20000] [--law dsmc]

Runs ``p15035 montecarlo`` of one law on the robust scenario as a child process for
each number of runs and reports its wall time and peak RSS (``ru_maxrss`` of the child,
``resource.getrusage(RUSAGE_CHILDREN)`` read after each run, so the largest study is run
last). Targets: 10 runs in < 3 s, peak RSS < 1 GB per process whatever the runs.
Then runs the same study in this process and on a LocalCluster of 2 workers, one after the
other, and reports runs per second of each and whether runs.csv is byte-identical.
"""

from __future__ import annotations

import argparse
import filecmp
from pathlib import Path
import resource
import subprocess
import sys
import tempfile
import time

from common import add_results_option, update_results, verdict

ROBUST = Path(__file__).resolve().parents[1] / 'config' / 'scenarios' / 'robust.yaml'
RSS_TARGET_MB = 1024.0
SMALL_TARGET_S = 3.0
P15035 = [sys.executable, '-m', 'p15035_autopilot.cli.main']


def run(args: list[str]) -> float:
    t0 = time.perf_counter()
    subprocess.run(P15035 + args, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_results_option(p)
    p.add_argument('--runs', default='10,1000,10000,100000,1000000')
    p.add_argument('--dask-runs', type=int, default=20000)
    p.add_argument('--law', default='dsmc')
    args = p.parse_args()
    sizes = sorted(int(v) for v in args.runs.split(','))
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for n in sizes:
            wall = run(['montecarlo', '--scenario', str(ROBUST), '--runs', str(n), '--laws',
                        args.law, '--out', f'{tmp}/mc{n}'])
            # ru_maxrss of the children is the largest so far: sizes run in increasing order.
            rss_mb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
            csv_mb = Path(f'{tmp}/mc{n}/runs.csv').stat().st_size / 1e6
            rows.append((n, wall, rss_mb, csv_mb))
            print(f'{n:>8d} runs: {wall:8.2f} s, peak RSS {rss_mb:7.1f} MB, runs.csv '
                  f'{csv_mb:.1f} MB', flush=True)
            Path(f'{tmp}/mc{n}/runs.csv').unlink()
        dask = []
        for workers in (1, 2):
            wall = run(['montecarlo', '--scenario', str(ROBUST), '--runs', str(args.dask_runs),
                        '--laws', args.law, '--out', f'{tmp}/w{workers}', '--workers',
                        str(workers)])
            dask.append((workers, wall))
            print(f'{args.dask_runs} runs, --workers {workers}: {wall:.2f} s '
                  f'({args.dask_runs / wall:.0f} runs/s)', flush=True)
        same = filecmp.cmp(f'{tmp}/w1/runs.csv', f'{tmp}/w2/runs.csv', shallow=False)
        print(f'runs.csv byte-identical: {same}')
    body = [f'`python bench/montecarlo_scale.py --runs {args.runs}`: `p15035 montecarlo` of '
            f'`{args.law}` on the robust scenario (300 steps), a child process per size; '
            "peak RSS is the child's ru_maxrss.", '',
            '| runs | wall time [s] | peak RSS [MB] | runs.csv [MB] | target | verdict |',
            '| --- | --- | --- | --- | --- | --- |']
    for n, wall, rss, csv_mb in rows:
        target = (f'< {SMALL_TARGET_S:g} s' if n <= 10 else f'RSS < {RSS_TARGET_MB:g} MB')
        ok = wall < SMALL_TARGET_S if n <= 10 else rss < RSS_TARGET_MB
        body.append(f'| {n} | {wall:.2f} | {rss:.0f} | {csv_mb:.1f} | {target} | '
                    f'{verdict(ok)} |')
    body += ['', f'{args.dask_runs} runs in one command: in this process (`--workers 1`) '
             f'{dask[0][1]:.2f} s ({args.dask_runs / dask[0][1]:.0f} runs/s), on a LocalCluster '
             f'of 2 workers (`--workers 2`, start-up included) {dask[1][1]:.2f} s '
             f'({args.dask_runs / dask[1][1]:.0f} runs/s); runs.csv byte-identical: {same}.']
    update_results('(i) Monte Carlo scale and Dask', '\n'.join(body),
                   update=args.update_results)


if __name__ == '__main__':
    main()

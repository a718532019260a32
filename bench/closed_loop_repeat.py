"""Run the main job N times in a row: does any run lose a sample or fail a check.

    .venv/bin/python bench/closed_loop_repeat.py [--runs 20] [--busy 2] [--out DIR]

Runs ``python -m p15035_autopilot.cli.closed_loop`` ``--runs`` times, one after
the other, each in a fresh output directory (the first is the cold run: nothing of
the previous runs is reused but the page cache). ``--busy N`` also starts N busy
processes (a Python loop each) for the whole series, so that both cores of the
machine are loaded. Prints, per run, the exit code, the failed checks, the samples
recorded and the wall time; then ``failed [...]``, the runs that did not pass (the
issue's criterion: ``failed []``). Domain ``--domain-id`` (loopback only).
"""

from __future__ import annotations

if __name__ == '__main__':  # first act: the stop flag (issue 9)
    from p15035_autopilot.system.stop import install
    install()

import json
import os
from pathlib import Path
import sys
import time

from common import parse_series, series_parser, update_results
from p15035_autopilot.runners.processes import Child, Children
from p15035_autopilot.system.stop import STOP

BUSY = 'while True: pass'


def one_run(out: Path, domain_id: int, steps: int, timeout_s: float) -> dict:
    """Run the main job once; exit code, failed checks, samples, wall time."""
    t0 = time.monotonic()
    child = Child([sys.executable, '-m', 'p15035_autopilot.cli.closed_loop', '--out',
                   str(out), '--domain-id', str(domain_id), '--steps', str(steps),
                   '--timeout', str(timeout_s)], name='closed_loop', log=out.parent /
                  f'{out.name}.log')
    try:
        while child.alive() and not STOP:
            child.wait(0.2)
    finally:
        code = child.stop()
    wall = time.monotonic() - t0
    metrics_file = out / 'metrics.json'
    m = json.loads(metrics_file.read_text()) if metrics_file.exists() else {}
    failed = m.get('failed', ['no metrics.json: ' + child.output()[-300:].replace('\n', ' ')])
    return {'exit_code': code, 'failed': failed, 'imu': m.get('steps_recorded_imu'),
            'elevons': m.get('steps_recorded_elevons'), 'wall_s': round(wall, 2),
            'loop_s': m.get('wall_time_s')}


def series(runs: int, busy: int, root: Path, domain_id: int, steps: int,
           timeout_s: float) -> list[dict]:
    """Run ``runs`` main jobs in a row with ``busy`` busy processes; one dict per run."""
    load = Children()
    results = []
    try:
        for i in range(busy):
            load.start(f'busy{i}', [sys.executable, '-c', BUSY], root)
        for i in range(runs):
            if STOP:
                break
            r = one_run(root / f'busy{busy}_run{i:02d}', domain_id, steps, timeout_s)
            results.append(r)
            print(f'busy {busy} run {i:2d}: exit {r["exit_code"]}, failed {r["failed"]}, '
                  f'imu {r["imu"]}, elevons {r["elevons"]}, loop {r["loop_s"]} s, total '
                  f'{r["wall_s"]} s; load {os.getloadavg()[0]:.1f}', flush=True)
    finally:
        load.stop(timeout_s=1.0)
    return results


def main() -> int:
    p = series_parser(__doc__.splitlines()[0], runs=20, domain_id=95)
    p.add_argument('--steps', type=int, default=400)
    p.add_argument('--timeout', type=float, default=120.0)
    args, root = parse_series(p, 'closed_loop_repeat_')
    rows, failed = [], []
    for busy in args.busy:
        results = series(args.runs, busy, root, args.domain_id, args.steps, args.timeout)
        bad = [i for i, r in enumerate(results) if r['exit_code'] != 0 or r['failed']]
        failed += [f'busy{busy}:run{i}' for i in bad]
        loops = [r['loop_s'] for r in results if r['loop_s']]
        rows.append(f'| {busy} | {len(results)} | {len(results) - len(bad)} | {bad} | '
                    f'{min(loops):.1f}-{max(loops):.1f} |' if loops else
                    f'| {busy} | {len(results)} | 0 | {bad} | — |')
        print(f'busy {busy}: {len(results)} runs, failed {bad}', flush=True)
    if STOP:
        print('stopped by a signal', file=sys.stderr)
        return 0
    print(f'failed {failed}')
    body = [f'`python bench/closed_loop_repeat.py --runs {args.runs}`: the main job '
            f'({args.steps} lockstep steps, three nodes + recorder) {args.runs} times in a row '
            'per series, each in a fresh output directory, the first one cold; a series with '
            'N busy processes (a Python loop each) loading the cores. A run fails on a '
            'non-zero exit or any failed check (missing samples, lockstep difference, exit '
            f'codes, processes left). Failed runs: {failed}.', '',
            '| busy processes | runs | passed | failed runs | main loop wall time [s] |',
            '| --- | --- | --- | --- | --- |', *rows]
    update_results('(h) Main job, repeated', '\n'.join(body),
                   update=args.update_results)
    return 0


if __name__ == '__main__':
    sys.exit(main())

"""How long the main job takes to stop when signalled mid-run (issue 9: within 2 s).

    .venv/bin/python bench/closed_loop_stop.py [--runs 6] [--busy 0 2] [--out DIR]

Starts ``python -m p15035_autopilot.cli.closed_loop`` (its three nodes and the
recorder node as four children) for a run far longer than the measurement, waits
until plant_sim has received the start message (the loop is stepping), sends SIGINT
and SIGTERM in turn and measures the time until the runner has exited, i.e. until
all four children were stopped and reaped and the bag was finished. ``--busy N``
also loads the cores with N busy processes (a Python loop each). Prints each run
and, per series, the largest and the mean time; ``failed [...]`` lists the runs that
did not exit 0 within 2 s or left an unfinished bag.
"""

from __future__ import annotations

if __name__ == '__main__':  # first act: the stop flag (issue 9)
    from p15035_autopilot.system.stop import install
    install()

import os
from pathlib import Path
import signal
import sys
import time

from common import parse_series, series_parser, update_results
from p15035_autopilot.runners.processes import Child, Children
from p15035_autopilot.system.stop import STOP

BUSY = 'while True: pass'
BUDGET_S = 2.0
UP_TIMEOUT_S = 120.0


def bag_finished(bag: Path) -> bool:
    """Tell whether the bag has its metadata.yaml and an MCAP file with a summary."""
    from mcap.reader import make_reader
    files = sorted(bag.glob('*.mcap'))
    if not files or not (bag / 'metadata.yaml').is_file():
        return False
    with files[0].open('rb') as f:
        return make_reader(f).get_summary() is not None


def one_stop(out: Path, sig: int, domain_id: int) -> dict:
    """Start the main job, signal it once the loop steps; the stop time [s] and facts."""
    child = Child([sys.executable, '-m', 'p15035_autopilot.cli.closed_loop', '--out',
                   str(out), '--domain-id', str(domain_id), '--steps', '1000000',
                   '--timeout', '600'], name='closed_loop', log=out.parent / f'{out.name}.log')
    plant_log = out / 'plant_sim.log'
    try:
        end = time.monotonic() + UP_TIMEOUT_S
        while not (plant_log.exists() and 'start received' in plant_log.read_text()):
            if STOP or not child.alive() or time.monotonic() > end:
                return {'stop_s': None, 'exit_code': child.stop(), 'bag': False}
            time.sleep(0.05)
        time.sleep(1.0)  # well into the run
        t0 = time.monotonic()
        child.signal(sig)
        code = child.wait(30.0)
        stop_s = time.monotonic() - t0
    finally:
        code = child.stop()
    return {'stop_s': stop_s, 'exit_code': code, 'bag': bag_finished(out / 'bag')}


def main() -> int:
    p = series_parser(__doc__.splitlines()[0], runs=6, domain_id=96)
    args, root = parse_series(p, 'closed_loop_stop_')
    rows, failed = [], []
    for busy in args.busy:
        load = Children()
        times = []
        try:
            for i in range(busy):
                load.start(f'busy{i}', [sys.executable, '-c', BUSY], root)
            for i in range(args.runs):
                if STOP:
                    break
                sig = (signal.SIGINT, signal.SIGTERM)[i % 2]
                r = one_stop(root / f'busy{busy}_run{i:02d}', sig, args.domain_id)
                ok = (r['stop_s'] is not None and r['stop_s'] <= BUDGET_S
                      and r['exit_code'] == 0 and r['bag'])
                if not ok:
                    failed.append(f'busy{busy}:run{i}')
                if r['stop_s'] is not None:
                    times.append(r['stop_s'])
                stop = 'not started' if r['stop_s'] is None else f'{r["stop_s"]:.3f} s'
                print(f'busy {busy} run {i}: {signal.Signals(sig).name} -> exit '
                      f'{r["exit_code"]} after {stop}, bag finished {r["bag"]}; load '
                      f'{os.getloadavg()[0]:.1f}', flush=True)
        finally:
            load.stop(timeout_s=1.0)
        if times:
            rows.append(f'| {busy} | {len(times)} | {max(times):.2f} | '
                        f'{sum(times) / len(times):.2f} |')
            print(f'busy {busy}: max {max(times):.3f} s, mean {sum(times) / len(times):.3f} s',
                  flush=True)
    if STOP:
        print('stopped by a signal', file=sys.stderr)
        return 0
    print(f'failed {failed}')
    body = [f'`python bench/closed_loop_stop.py --runs {args.runs}`: the main job (three '
            'nodes + the recorder node, four children) signalled 1 s into a long run, '
            'SIGINT and SIGTERM in turn; time from the signal until the runner has exited '
            '(every child stopped and reaped, the bag finished). A run fails above '
            f'{BUDGET_S:g} s, on a non-zero exit or an unfinished bag. Failed runs: {failed}.',
            '', '| busy processes | stops | max [s] | mean [s] |', '| --- | --- | --- | --- |',
            *rows]
    update_results('(k) Main job, stop on a signal', '\n'.join(body),
                   update=args.update_results)
    return 0


if __name__ == '__main__':
    sys.exit(main())

"""Issue 17's speed target: a 1000-run battery study of every law in under 3 minutes.

Runs ``p15035 study --battery config/scenarios/battery.yaml --params config/tuned/battery
--runs 1000 --seed 4242`` in this process (the command's own code path; BLAS on one
thread, as the p15035 CLI sets it), prints the wall time per family and in total with
the load average before and after, and replaces section (l) of bench/RESULTS.md.

    .venv/bin/python bench/battery_study.py [--runs 1000] [--out DIR]
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
import sys
import time

from common import add_results_option, update_results, verdict

# BLAS on one thread, as the p15035 CLI sets it, before numpy loads (in main()).
os.environ.setdefault('OPENBLAS_NUM_THREADS', '1')

ROOT = Path(__file__).resolve().parents[1]
TARGET_S = 180.0


def main(argv=None) -> int:
    from p15035_autopilot.control.autopilot import LAWS
    from p15035_autopilot.params.files import load_params
    from p15035_autopilot.study.battery import load_battery, run_battery
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--runs', type=int, default=1000)
    ap.add_argument('--seed', type=int, default=4242)
    ap.add_argument('--battery', type=Path, default=ROOT / 'config' / 'scenarios' /
                    'battery.yaml')
    ap.add_argument('--params', type=Path, default=ROOT / 'config' / 'tuned' / 'battery')
    ap.add_argument('--no-results', action='store_true', help='do not touch RESULTS.md')
    ap.add_argument('--out', type=Path, default=None,
                    help="also write the study's report.json, table.md and figures here "
                         '(after the timing)')
    add_results_option(ap)
    args = ap.parse_args(argv)
    load0 = os.getloadavg()
    t0 = time.perf_counter()
    battery = load_battery(args.battery).with_seed(args.seed)
    params, _ = load_params(args.params) if args.params.is_dir() else ({}, {})
    base = battery.families[0].scenario
    configs = {law: base.config(law).with_changes(**params.get(law, {})) for law in LAWS}
    per_family = {}

    def progress(name, seconds):
        per_family[name] = seconds
        print(f'{name:28s} {seconds:6.1f} s  load {os.getloadavg()[0]:.1f}', flush=True)
    report, per_run = run_battery(battery, configs, args.runs, progress=progress,
                                  keep_runs=True)
    wall = time.perf_counter() - t0
    load1 = os.getloadavg()
    ok = wall < TARGET_S
    line = (f'{len(battery.families)} families x {len(configs)} laws x {args.runs} runs: '
            f'{wall:.1f} s (target < {TARGET_S:.0f} s: {verdict(ok)}); load average '
            f'{load0[0]:.1f} before, {load1[0]:.1f} after (1 min)')
    print(line)
    if args.out is not None:
        from p15035_autopilot.study.battery import write_outputs
        report['battery_file'] = str(args.battery)
        write_outputs(args.out, report, per_run)
    if not args.no_results:
        rows = '\n'.join(f'| {k} | {v:.1f} |' for k, v in per_family.items())
        sets = (args.params.relative_to(ROOT) if args.params.is_relative_to(ROOT)
                else args.params)
        body = (f'`python bench/battery_study.py --runs {args.runs}` (seed {args.seed}, '
                f'the study of `p15035 study --battery`, every registered law, tuned sets '
                f'of {sets}; '
                f'recommended: {report["recommended"]}). The machine is shared: '
                f'wall times move with the load.\n\n{line}.\n\n'
                f'| family | wall [s] |\n| --- | --- |\n{rows}\n')
        update_results('(l) Battery study wall time', body, update=args.update_results)
    return 0


if __name__ == '__main__':
    sys.exit(main())

"""(j) Wall time of ``p15035 tune`` for every law at a budget on the robust scenario.

    .venv/bin/python bench/tune_wall.py [--laws dsmc,mrsmc,dsmc-de,pid,lqr,...]
                                        [--budget 200] [--workers 1]

Runs the command as a child process (as a user would) and reports the total and the
per-law wall time from its tune.json. Target: < 15 min for 6 laws at budget 200.
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
import subprocess
import sys
import tempfile
import time

from common import add_results_option, update_results, verdict

ROOT = Path(__file__).resolve().parents[1]
ROBUST = ROOT / 'config' / 'scenarios' / 'robust.yaml'
TARGET_S = 15 * 60.0


def main() -> None:
    from p15035_autopilot.study.tune import SPACES
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_results_option(p)
    p.add_argument('--laws', default=','.join(SPACES))
    p.add_argument('--budget', type=int, default=200)
    p.add_argument('--workers', type=int, default=1)
    args = p.parse_args()
    load_start = os.getloadavg()[0]
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        subprocess.run([sys.executable, '-m', 'p15035_autopilot.cli.main', 'tune', '--scenario',
                        str(ROBUST), '--laws', args.laws, '--budget', str(args.budget),
                        '--out', tmp, '--workers', str(args.workers)], check=True)
        wall = time.perf_counter() - t0
        load_end = os.getloadavg()[0]
        report = json.loads((Path(tmp) / 'tune.json').read_text())
    per_law = ', '.join(f'{law} {r["seconds"]:.0f} s ({r["evaluations"]} evaluations)'
                        for law, r in report['laws'].items())
    n = len(report['laws'])
    load = f'load average {load_start:.1f} at the start, {load_end:.1f} at the end'
    print(f'{n} laws, budget {args.budget}, {report["train_runs"]} training runs: {wall:.0f} s '
          f'({load}) target < {TARGET_S:.0f} s: {verdict(wall < TARGET_S)}')
    print(per_law)
    body = [f'`python bench/tune_wall.py --laws {args.laws} --budget {args.budget} --workers '
            f'{args.workers}`: `p15035 tune` on the robust scenario, {report["train_runs"]} '
            'training runs per evaluation.', '',
            '| laws | budget | wall time [s] | target | verdict |',
            '| --- | --- | --- | --- | --- |',
            f'| {n} | {args.budget} | {wall:.0f} | < {TARGET_S:.0f} s | '
            f'{verdict(wall < TARGET_S)} |', '', f'Per law: {per_law}. One-minute {load}.']
    update_results('(j) Tuning wall time', '\n'.join(body),
                   update=args.update_results)


if __name__ == '__main__':
    main()

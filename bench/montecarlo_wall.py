"""(e) Wall time of a 1000-run x 300-step x 5-law Monte Carlo on the robust scenario.

    .venv/bin/python bench/montecarlo_wall.py [--runs N] [--out DIR]

Times the whole study as ``p15035 montecarlo`` runs it (drawing the plants, the batch
simulations, the metrics, runs.csv, summary.md and the box plots), and separately the
simulation + metrics part. Target: <= 10 s.
"""

from __future__ import annotations

import argparse
from pathlib import Path
import tempfile
import time

from common import add_results_option, update_results, verdict
from p15035_autopilot.sim.scenarios import load_scenario
from p15035_autopilot.study.montecarlo import DEFAULT_LAWS, montecarlo, run_study

TARGET_S = 10.0
ROBUST = Path(__file__).resolve().parents[1] / 'config' / 'scenarios' / 'robust.yaml'


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_results_option(p)
    p.add_argument('--runs', type=int, default=1000)
    p.add_argument('--out', type=Path, default=None)
    args = p.parse_args()
    sc = load_scenario(ROBUST)
    t0 = time.perf_counter()
    _, timing, _ = run_study(sc, args.runs, DEFAULT_LAWS)
    sim_s = time.perf_counter() - t0
    with tempfile.TemporaryDirectory() as tmp:
        out = args.out or Path(tmp)
        t0 = time.perf_counter()
        montecarlo(sc, args.runs, DEFAULT_LAWS, out)
        total_s = time.perf_counter() - t0
    per_law = ', '.join(f'{law} {t:.2f} s' for law, t in timing.items())
    print(f'simulation + metrics: {sim_s:.2f} s ({per_law})')
    print(f'whole study with files and plots: {total_s:.2f} s  target <= {TARGET_S:g} s: '
          f'{verdict(total_s <= TARGET_S)}')
    body = [f'`python bench/montecarlo_wall.py --runs {args.runs}`: robust scenario, '
            f'{args.runs} runs x {sc.steps} steps x {len(DEFAULT_LAWS)} laws.', '',
            '| part | wall time [s] | target | verdict |', '| --- | --- | --- | --- |',
            f'| simulation + metrics | {sim_s:.2f} | — | — |',
            f'| whole study (+ runs.csv, summary.md, box plots) | {total_s:.2f} | '
            f'<= {TARGET_S:g} s | {verdict(total_s <= TARGET_S)} |', '',
            f'Per law (simulation + metrics): {per_law}.']
    update_results('(e) Monte Carlo wall time', '\n'.join(body),
                   update=args.update_results)


if __name__ == '__main__':
    main()

"""``p15035 tune``: tune laws by one procedure on training draws."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import sys

from .common import add_dask_arguments, nonneg_int, positive_int


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Add this subcommand to ``p15035``."""
    p = subparsers.add_parser('tune', help='tune laws by one procedure on training draws')
    p.add_argument('--scenario', type=Path, required=True, metavar='FILE',
                   help='scenario YAML whose draws the laws are tuned on')
    p.add_argument('--laws', default='dsmc,mrsmc,dsmc-de,pid,lqr', metavar='LAW,LAW',
                   help='comma-separated laws to tune')
    p.add_argument('--budget', type=positive_int, default=200, metavar='N',
                   help='objective evaluations per law (default 200)')
    p.add_argument('--train-runs', type=positive_int, default=300, metavar='N',
                   help='training runs per evaluation (default 300)')
    p.add_argument('--seed', type=nonneg_int, default=None,
                   help="training seed (default: the scenario's; keep it apart from the "
                        'evaluation seed)')
    p.add_argument('--out', type=Path, required=True, metavar='DIR',
                   help='write DIR/LAW.yaml per law and DIR/tune.json')
    add_dask_arguments(p)
    p.add_argument('--json', action='store_true', help='print the report as JSON on stdout')
    return p


def run(args: argparse.Namespace) -> int:
    from ..study.montecarlo import close_client, open_client, parse_laws
    from ..sim.scenarios import load_scenario
    from ..study.tune import tune
    laws = parse_laws(args.laws)
    scenario = load_scenario(args.scenario)
    if args.seed is not None:
        scenario = scenario.with_seed(args.seed)
    client = None
    if args.scheduler or args.workers > 1:
        client = open_client(args.workers, args.scheduler)
    try:
        report = tune(scenario, laws, args.out, budget=args.budget,
                      train_runs=args.train_runs, client=client,
                      scenario_path=str(args.scenario))
    finally:
        close_client(client)
    if args.json:
        json.dump(report, sys.stdout, indent=2, allow_nan=False)
        sys.stdout.write('\n')
    else:
        for law, r in report['laws'].items():
            t, s0 = r['training'], r['start']['training']
            print(f'{law:10s} J {s0["objective"]:8.4g} -> {t["objective"]:8.4g}  success '
                  f'{s0["success_rate"]:6.1%} -> {t["success_rate"]:6.1%}  '
                  f'{r["evaluations"]} evaluations, {r["seconds"]:.1f} s  {r["file"]}')
        print(f'total {report["seconds"]:.1f} s; wrote {args.out / "tune.json"}')
    return 0

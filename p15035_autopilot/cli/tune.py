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
    source = p.add_mutually_exclusive_group(required=True)
    source.add_argument('--scenario', type=Path, metavar='FILE',
                        help='scenario YAML whose draws the laws are tuned on')
    source.add_argument('--battery', type=Path, metavar='FILE',
                        help='battery YAML: tune on the mixture of its training families '
                             '(p15035_autopilot.study.battery_tune)')
    p.add_argument('--laws', default=None, metavar='LAW,LAW',
                   help='comma-separated laws to tune (default dsmc,mrsmc,dsmc-de,pid,lqr; '
                        'with --battery every law with a search space)')
    p.add_argument('--budget', type=positive_int, default=200, metavar='N',
                   help='objective evaluations per law (default 200)')
    p.add_argument('--train-runs', type=positive_int, default=None, metavar='N',
                   help='training runs per evaluation (default 300; with --battery runs '
                        'per training family, default 64)')
    p.add_argument('--objective', choices=('mean', 'regret'), default='mean',
                   help="--battery: 'mean' of a cost per training family (the shipped "
                        "sets'), or 'regret' against every law's --start set "
                        '(docs/study.md, Tuning)')
    p.add_argument('--start', type=Path, default=None, metavar='DIR',
                   help='--battery: start each law from its tuned set in DIR (LAW.yaml)')
    p.add_argument('--validation-seed', type=nonneg_int, default=777, metavar='S',
                   help='--battery: seed of the validation draws of the training families')
    p.add_argument('--seed', type=nonneg_int, default=None,
                   help="training seed (default: the scenario's; keep it apart from the "
                        'evaluation seed)')
    p.add_argument('--out', type=Path, required=True, metavar='DIR',
                   help='write DIR/LAW.yaml per law and DIR/tune.json')
    add_dask_arguments(p)
    p.add_argument('--jobs', type=positive_int, default=None, metavar='N',
                   help="without Dask: local processes evaluating each generation's "
                        'candidates (default: the CPUs this process may use; 1: here); the '
                        'same result')
    p.add_argument('--json', action='store_true', help='print the report as JSON on stdout')
    return p


def run(args: argparse.Namespace) -> int:
    if args.battery is not None:
        return _run_battery(args)
    from ..study.montecarlo import close_client, open_client, parse_laws
    from ..sim.scenarios import load_scenario
    from ..study.tune import tune
    laws = parse_laws(args.laws or 'dsmc,mrsmc,dsmc-de,pid,lqr')
    args.train_runs = args.train_runs or 300
    scenario = load_scenario(args.scenario)
    if args.seed is not None:
        scenario = scenario.with_seed(args.seed)
    client = None
    if args.scheduler or args.workers > 1:
        client = open_client(args.workers, args.scheduler)
    from ..study.local_pool import available_cpus
    try:
        report = tune(scenario, laws, args.out, budget=args.budget,
                      train_runs=args.train_runs, client=client,
                      scenario_path=str(args.scenario), jobs=args.jobs or available_cpus())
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


def _run_battery(args: argparse.Namespace) -> int:
    from ..study.battery import load_battery
    from ..study.battery_tune import DEFAULT_TRAIN_RUNS, tune_battery
    from ..study.montecarlo import close_client, open_client, parse_laws
    from ..study.tune import SPACES
    laws = parse_laws(args.laws or ','.join(SPACES))
    battery = load_battery(args.battery)
    if args.seed is not None:
        battery = battery.with_seed(args.seed)
    if args.validation_seed == battery.seed:
        raise ValueError('--validation-seed must differ from the training seed')
    start = {}
    if args.start is not None:
        from ..params.files import load_params
        start = load_params(args.start)[0]     # every law's: the objective's references
    client = None
    if args.scheduler or args.workers > 1:
        client = open_client(args.workers, args.scheduler)

    def progress(law, r):
        if not args.json:
            t, v = r['training'], r['validation']
            print(f'{law:10s} J {r["start"]["training"]["objective"]:8.4g} -> '
                  f'{t["objective"]:8.4g} (validation {v["objective"]:8.4g})  success '
                  f'{t["success_rate"]:6.1%} (validation {v["success_rate"]:6.1%})  '
                  f'{r["evaluations"]} evaluations, {r["seconds"]:.1f} s', flush=True)
    try:
        report = tune_battery(battery, laws, args.out, budget=args.budget,
                              train_runs=args.train_runs or DEFAULT_TRAIN_RUNS,
                              validation_seed=args.validation_seed,
                              battery_path=str(args.battery),
                              start={k: v for k, v in start.items() if k in laws},
                              reference=start, client=client, progress=progress,
                              objective=args.objective)
    finally:
        close_client(client)
    if args.json:
        json.dump(report, sys.stdout, indent=2, allow_nan=False)
        sys.stdout.write('\n')
    else:
        print(f'total {report["seconds"]:.1f} s; wrote {args.out / "tune.json"}')
    return 0

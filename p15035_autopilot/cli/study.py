"""``p15035 study --battery FILE``: every law on every family of a battery, and regret."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import sys

from .common import nonneg_int, positive_int
from ..control.autopilot import LAWS


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Add this subcommand to ``p15035``."""
    p = subparsers.add_parser('study', help='every law on every family of a battery: '
                                            'success, P95 RMS/TV, regret, recommendation')
    p.add_argument('--battery', type=Path, required=True, metavar='FILE',
                   help='battery YAML (config/scenarios/battery.yaml)')
    p.add_argument('--params', type=Path, default=None, metavar='FILE|DIR',
                   help='tuned parameters (a directory of LAW.yaml files; laws without a '
                        'file fly the defaults)')
    p.add_argument('--laws', default=','.join(LAWS), metavar='LAW,LAW',
                   help='comma-separated laws (default: every registered law)')
    p.add_argument('--runs', type=positive_int, default=200, help='runs per family (200)')
    p.add_argument('--seed', type=nonneg_int, default=None,
                   help="seed of the draws (default: the battery's; family i draws from "
                        'seed * 100 + i)')
    p.add_argument('--out', type=Path, default=None, metavar='DIR',
                   help='write DIR/report.json, DIR/table.md, DIR/regret.png and '
                        'DIR/pareto_FAMILY.png')
    p.add_argument('--no-figures', action='store_true', help='skip the figures')
    p.add_argument('--json', action='store_true', help='print the report as JSON on stdout')
    return p


def run(args: argparse.Namespace) -> int:
    from ..params.files import load_params
    from ..study.battery import clean, load_battery, run_battery, worst_markdown, write_outputs
    from ..study.montecarlo import parse_laws
    laws = parse_laws(args.laws)
    battery = load_battery(args.battery)
    if args.seed is not None:
        battery = battery.with_seed(args.seed)
    params, sources = load_params(args.params, laws) if args.params else ({}, {})
    base = battery.families[0].scenario
    configs = {law: base.config(law).with_changes(**params.get(law, {})) for law in laws}
    figures = args.out is not None and not args.no_figures

    def progress(name, seconds):
        print(f'{name}: {seconds:.1f} s', file=sys.stderr)
    report, per_run = run_battery(battery, configs, args.runs, sources=sources,
                                  keep_runs=True,
                                  progress=progress if sys.stderr.isatty() else None)
    report['battery_file'] = str(args.battery)
    if args.out is not None:
        write_outputs(args.out, report, per_run, figures=figures)
    if args.json:
        json.dump(clean(report), sys.stdout, indent=1, allow_nan=False)
        sys.stdout.write('\n')
    else:
        print(f'recommended: {report["recommended"]} ({report["recommendation_rule"]})')
        print(worst_markdown(report), end='')
        print(f'{len(battery.families)} families x {len(laws)} laws x {args.runs} runs in '
              f'{report["seconds"]:.1f} s' + (f'; wrote {args.out}' if args.out else ''))
    return 0

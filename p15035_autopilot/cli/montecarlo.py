"""``p15035 montecarlo``: a Monte Carlo robustness study over a scenario file."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import sys

from .common import add_dask_arguments, nonneg_int, positive_int
from ..control.autopilot import LAWS


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Add this subcommand to ``p15035``."""
    p = subparsers.add_parser('montecarlo',
                              help='Monte Carlo robustness study over a scenario file')
    p.add_argument('--scenario', type=Path, required=True, metavar='FILE',
                   help='scenario YAML (see config/scenarios/)')
    p.add_argument('--runs', type=positive_int, default=200, help='runs (default 200)')
    p.add_argument('--laws', default='dsmc,mrsmc,dsmc-de,pid,lqr', metavar='LAW,LAW',
                   help=f'comma-separated laws from {sorted(LAWS)}')
    p.add_argument('--seed', type=nonneg_int, default=None,
                   help="seed of the draws (default: the scenario's; use another one for "
                        'held-out evaluation of tuned parameters)')
    p.add_argument('--params', type=Path, default=None, metavar='FILE|DIR',
                   help='tuned parameters: one YAML file, or a directory of LAW.yaml files '
                        '(laws without a file fly the scenario defaults)')
    p.add_argument('--out', type=Path, required=True, metavar='DIR',
                   help='write DIR/runs.csv and DIR/summary.md (and the figures)')
    add_dask_arguments(p)
    p.add_argument('--chunk-runs', type=positive_int, default=None, metavar='N',
                   help='runs simulated together (default 1000; memory grows with it)')
    p.add_argument('--figures', action='store_true',
                   help='also draw DIR/boxplots.png and DIR/pareto.png (about 1 s)')
    p.add_argument('--json', action='store_true', help='print the report as JSON on stdout')
    return p


def run(args: argparse.Namespace) -> int:
    from ..study.montecarlo import (close_client, ClusterLost, DEFAULT_CHUNK_RUNS, montecarlo,
                                    open_client, parse_laws)
    from ..sim.scenarios import load_scenario
    from ..params.files import load_params
    laws = parse_laws(args.laws)
    scenario = load_scenario(args.scenario)
    if args.seed is not None:
        scenario = scenario.with_seed(args.seed)
    params, sources = load_params(args.params, laws) if args.params else ({}, {})
    client = None
    if args.scheduler or args.workers > 1:
        client = open_client(args.workers, args.scheduler)
    try:
        result = montecarlo(scenario, args.runs, laws, args.out, params=params,
                            sources=sources, figures=args.figures,
                            chunk_runs=args.chunk_runs or DEFAULT_CHUNK_RUNS, client=client,
                            progress=sys.stderr.isatty())
    except ClusterLost as exc:
        # One line and exit 1; runs.csv was not written (its partial file is removed).
        print(f'p15035 montecarlo: error: {exc}; no runs.csv written', file=sys.stderr)
        return 1
    finally:
        close_client(client)
    if args.json:
        json.dump(result, sys.stdout, indent=2, allow_nan=False)
        sys.stdout.write('\n')
    else:
        print(f'{"law":10s} {"success [95 % CI]":>24s}  ' + '  '.join(
            f'{m + " p50/p95":>30s}' for m in ('rms_tracking_error_deg', 'total_variation_deg')))
        for law, entry in result['laws'].items():
            cells = []
            for m in ('rms_tracking_error_deg', 'total_variation_deg'):
                q = entry[m]
                cells.append(f'{_fmt_opt(q["p50"]):>14s}/{_fmt_opt(q["p95"]):<15s}')
            lo, hi = entry['success_ci95']
            print(f'{law:10s} {entry["success_rate"]:7.1%} [{lo:6.1%}, {hi:6.1%}]  '
                  + '  '.join(cells))
        print(f'wrote {args.out / "runs.csv"}, {args.out / "summary.md"}'
              + (', boxplots.png and pareto.png' if args.figures else ''))
    return 0


def _fmt_opt(v) -> str:
    return 'inf' if v is None else f'{v:.4g}'

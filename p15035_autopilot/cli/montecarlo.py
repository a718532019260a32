"""``p15035 montecarlo``: a Monte Carlo robustness study over a scenario file."""

from __future__ import annotations

import argparse
import errno
import json
import os
from pathlib import Path
import shutil
import sys
import tempfile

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
    p.add_argument('--jobs', type=positive_int, default=None, metavar='N',
                   help='without Dask: local processes computing chunks (default: the CPUs '
                        'this process may use; 1: all in this process); same output bytes')
    p.add_argument('--chunk-runs', type=positive_int, default=None, metavar='N',
                   help='runs simulated together (default 4096; memory grows with it)')
    p.add_argument('--figures', action='store_true',
                   help='also draw DIR/boxplots.png and DIR/pareto.png (about 1 s)')
    p.add_argument('--json', action='store_true', help='print the report as JSON on stdout')
    return p


def run(args: argparse.Namespace) -> int:
    from ..study.montecarlo import (close_client, ClusterLost, DEFAULT_CHUNK_RUNS, montecarlo,
                                    open_client, parse_laws)
    from ..sim.scenarios import load_scenario
    from ..params.files import load_params
    from ..study.local_pool import available_cpus
    laws = parse_laws(args.laws)
    chunk_runs = min(args.chunk_runs or DEFAULT_CHUNK_RUNS, args.runs)
    # Local processes: never more than the chunks (a one-chunk study stays in here).
    jobs = min(args.jobs or available_cpus(), -(-args.runs // chunk_runs))
    check_footprint(args.runs, None, len(laws), chunk_runs, args.out, jobs)  # before design
    scenario = load_scenario(args.scenario)
    if args.seed is not None:
        scenario = scenario.with_seed(args.seed)
    check_out(args.out)
    check_footprint(args.runs, scenario.steps, len(laws), chunk_runs, args.out, jobs)
    params, sources = load_params(args.params, laws) if args.params else ({}, {})
    client = None
    if args.scheduler or args.workers > 1:
        client = open_client(args.workers, args.scheduler)
    try:
        result = montecarlo(scenario, args.runs, laws, args.out, params=params,
                            sources=sources, figures=args.figures,
                            chunk_runs=chunk_runs, client=client,
                            progress=sys.stderr.isatty(), jobs=jobs)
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


CHUNK_BYTES_PER_STEP = 100
"""Memory of one run, one law and one step inside a chunk [B] (30 MB at 1000 x 300)."""
CSV_ROW_BYTES = 400
"""A runs.csv row (one run and law), a generous bound [B] (measured: about 250)."""


def footprint(runs: int, steps: int, laws: int, chunk_runs: int,
              jobs: int = 1) -> tuple[int, int]:
    """Return the memory and the disk [B] a study needs (estimates with margins).

    Memory: a chunk's trajectories in each of ``jobs`` processes, plus one metric column
    over every run reduced at the end (with the copies of its sort). Disk: runs.csv
    (temporary name, then renamed) and the per-run metric files of the reduction.
    """
    from ..study.montecarlo import Reducer
    memory = jobs * laws * chunk_runs * steps * CHUNK_BYTES_PER_STEP + 3 * 8 * runs + 200 * (
        -(-runs // chunk_runs))
    disk = runs * laws * (CSV_ROW_BYTES + 8 * len(Reducer.COLUMNS))
    return memory, disk


def available_memory() -> int:
    """Return /proc/meminfo's MemAvailable [B] (the physical memory where it is missing)."""
    try:
        for line in Path('/proc/meminfo').read_text().splitlines():
            if line.startswith('MemAvailable:'):
                return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    return os.sysconf('SC_PAGE_SIZE') * os.sysconf('SC_PHYS_PAGES')


def _size(n: float) -> str:
    for unit in ('B', 'kB', 'MB', 'GB', 'TB', 'PB'):
        if n < 1000 or unit == 'PB':
            return f'{n:.3g} {unit}'
        n /= 1000
    return f'{n:.3g} PB'


def check_footprint(runs: int, steps: int | None, laws: int, chunk_runs: int,
                    out: Path, jobs: int = 1) -> None:
    """Refuse a study that cannot fit in memory (ValueError) or on disk (OSError ENOSPC).

    ``steps`` None: the check before the scenario is read (with the shortest run). Too
    little free disk is the machine's state, not a bad argument: an ``OSError`` (the
    command's one line and exit 1, as a disk that fills while writing), not exit 2.
    """
    memory, disk = footprint(runs, steps or 2, laws, chunk_runs, jobs)
    what = (f'--runs {runs} x {laws} laws' + (f' x {steps} steps' if steps else '')
            + f' (chunks of {chunk_runs} runs)')
    have = available_memory()
    if memory > have:
        hint = ' or a smaller --chunk-runs' if chunk_runs > 1 else ''
        raise ValueError(f'{what} needs about {_size(memory)} of memory, {_size(have)} '
                         f'available: use fewer runs{hint}')
    free = shutil.disk_usage(_existing(out)).free
    if disk > free:
        raise OSError(errno.ENOSPC, f'no space left on the device: {what} writes about '
                      f'{_size(disk)}, {_size(free)} free; nothing written', str(out))


def _existing(path: Path) -> Path:
    path = path.absolute()
    while not path.exists():
        path = path.parent
    return path


def check_out(out: Path) -> None:
    """Refuse (ValueError, one line) an --out that is no usable folder, before any run."""
    if out.exists() and not out.is_dir():
        raise ValueError(f'--out {out}: exists and is not a folder')
    base = _existing(out)
    if not base.is_dir():
        raise ValueError(f'--out {out}: {base} is not a folder')
    if not os.access(base, os.W_OK | os.X_OK):
        raise ValueError(f'--out {out}: {base} is not writable')
    try:
        out.mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=out).close()
    except OSError as exc:
        raise ValueError(f'--out {out}: cannot write there ({exc.strerror})') from None


def _fmt_opt(v) -> str:
    return 'inf' if v is None else f'{v:.4g}'

"""Wall time of ``p15035 fly --no-figures`` and where it goes, against another revision.

Usage::

    .venv/bin/python bench/fly_wall.py [--runs 5] [--revision REV] [--equal REV]
                                       [--update-results]

The command is issue 19's: ``p15035 fly --law pid --turbulence light --duration-s 120
--out DIR --no-figures`` (x8, prior model, 5 Hz). Printed, with the load average:

- total wall of the command (``python -m p15035_autopilot.cli``), min and median of
  ``--runs``; with ``--revision`` the same command in a ``git archive`` of REV (own
  PYTHONPATH, same virtualenv), alternated run by run with this tree, and the ratio;
- the split of one run in this tree, measured inside the real command by wrapping its
  functions: interpreter start, imports and parser, the scipy.linalg import (the
  Riccati solves of the prior's design and of the Kalman filter), the prior model with
  its design and file, JSBSim load, trim, the autopilot's construction, the flight loop,
  writing (CSV, metrics.json) and the rest;
- with ``--equal REV``: pid and dsmc-kf, light turbulence, seed 1, square:15:20, at 5 and
  50 Hz, flown in both trees: trajectory.csv and prior_model.yaml byte for byte and
  metrics.json but for wall time and paths. Exit 1 if they differ.

The target (issue 19) is under 0.8 s wall on an idle machine; at the loads of a shared
machine compare the ratio of alternated runs, not the absolute times.
"""

from __future__ import annotations

import argparse
import filecmp
import json
import os
from pathlib import Path
import resource
import statistics
import subprocess
import sys
import tarfile
import tempfile
import time

from common import add_results_option, update_results

ROOT = Path(__file__).resolve().parents[1]
ARGV = ('fly', '--law', 'pid', '--turbulence', 'light', '--duration-s', '120',
        '--no-figures')
"""Issue 19's command (``--out`` added per run)."""

SPLIT = r"""
import builtins, json, sys, time
t_start = time.perf_counter()
phases = {}
def add(name, dt):
    phases[name] = phases.get(name, 0.0) + dt
real_import = builtins.__import__
def timed_import(name, *a, **k):
    # The first import of scipy (whoever asks) is its own phase.
    if name.startswith('scipy') and 'scipy.linalg' not in sys.modules:
        t = time.perf_counter()
        try:
            return real_import(name, *a, **k)
        finally:
            add('scipy.linalg import', time.perf_counter() - t)
    return real_import(name, *a, **k)
builtins.__import__ = timed_import
from p15035_autopilot.cli import main as cli_main
cli_main._parser_for(sys.argv[1:])
from p15035_autopilot.cli import fly as cli_fly
from p15035_autopilot.control.autopilot import LateralAutopilot
from p15035_autopilot.flight import fly as flight_fly
from p15035_autopilot.flight.jsbsim_plant import JSBSimPlant
add('imports and parser', time.perf_counter() - t_start - phases.get('scipy.linalg import', 0))
def wrap(owner, attr, phase):
    inner = getattr(owner, attr)
    def timed(*a, **k):
        before = phases.get('scipy.linalg import', 0.0)
        t = time.perf_counter()
        try:
            return inner(*a, **k)
        finally:
            add(phase, time.perf_counter() - t
                - (phases.get('scipy.linalg import', 0.0) - before))
    setattr(owner, attr, timed)
wrap(cli_fly, 'write_prior', 'prior model, design, file')
wrap(JSBSimPlant, '__init__', 'JSBSim load')
wrap(JSBSimPlant, 'trim', 'trim')
wrap(LateralAutopilot, '__init__', 'autopilot (law, Kalman)')
wrap(flight_fly.Flight, 'write_csv', 'writing')
inner_fly = cli_fly.fly
def fly(*a, **k):
    flight = inner_fly(*a, **k)
    add('flight loop', flight.wall_s)
    return flight
cli_fly.fly = fly
inner_dump = cli_fly.atomic_write
def atomic_write(*a, **k):
    t = time.perf_counter()
    try:
        return inner_dump(*a, **k)
    finally:
        add('writing', time.perf_counter() - t)
cli_fly.atomic_write = atomic_write
import contextlib, io
with contextlib.redirect_stdout(io.StringIO()):
    rc = cli_main.main(sys.argv[1:])
total = time.perf_counter() - t_start
phases['rest'] = total - sum(phases.values())
print(json.dumps({'rc': rc, 'in_process_s': total, 'phases': phases}))
"""


def _cli(tree: Path) -> str:
    # Before the layout commit (7207d2f) the command line was one module.
    return ('p15035_autopilot.cli' if (tree / 'p15035_autopilot' / 'cli' / '__main__.py').exists()
            else 'p15035_autopilot')


def _env(tree: Path) -> dict:
    return {**os.environ, 'PYTHONPATH': str(tree)}


def total_wall(tree: Path, out: Path) -> tuple[float, float]:
    """(wall, CPU: user + system) [s] of one run of the command in ``tree``."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run([sys.executable, '-m', _cli(tree), *ARGV, '--out', str(out)], cwd=tree,
                   env=_env(tree), check=True, stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def split(out: Path) -> tuple[float, dict]:
    """(total wall [s], phases [s]) of one run in this tree."""
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, '-c', SPLIT, *ARGV, '--out', str(out)], cwd=ROOT,
                          env=_env(ROOT), check=True, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    data = json.loads(proc.stdout.strip().splitlines()[-1])
    phases = {'interpreter start': wall - data['in_process_s'], **data['phases']}
    return wall, phases


def export(revision: str, into: Path) -> Path:
    """Write the tree of ``revision`` into ``into`` (git archive); return it."""
    archive = into / 'tree.tar'
    with open(archive, 'wb') as f:
        proc = subprocess.run(['git', 'archive', '--format=tar', revision], cwd=ROOT,
                              stdout=f, stderr=subprocess.PIPE)
    if proc.returncode != 0:
        raise SystemExit(f'git archive {revision} failed: {proc.stderr.decode().strip()}')
    tree = into / 'tree'
    with tarfile.open(archive) as t:
        t.extractall(tree, filter='data')
    return tree


EQUAL_CASES = [(law, hz) for law in ('pid', 'dsmc-kf') for hz in (5, 50)]


def _fly_case(tree: Path, law: str, hz: int, out: Path) -> None:
    subprocess.run([sys.executable, '-m', _cli(tree), 'fly', '--law', law, '--turbulence',
                    'light', '--seed', '1', '--rate-hz', str(hz), '--reference',
                    'square:15:20', '--duration-s', '120', '--out', str(out), '--no-figures'],
                   cwd=tree, env=_env(tree), check=True, stdout=subprocess.DEVNULL)


def equal(other: Path, tmp: Path) -> list[str]:
    """Fly :data:`EQUAL_CASES` in this tree and ``other``; return what differs."""
    diffs = []
    for law, hz in EQUAL_CASES:
        a, b = tmp / f'this-{law}-{hz}', tmp / f'other-{law}-{hz}'
        _fly_case(ROOT, law, hz, a)
        _fly_case(other, law, hz, b)
        for name in ('trajectory.csv', 'prior_model.yaml'):
            if not filecmp.cmp(a / name, b / name, shallow=False):
                diffs.append(f'{law} {hz} Hz: {name}')
        ma, mb = (json.loads((d / 'metrics.json').read_text()) for d in (a, b))
        for key in ('wall_s', 'real_time_factor', 'trajectory_csv', 'model'):
            ma.pop(key, None)
            mb.pop(key, None)
        if ma != mb:
            keys = sorted(k for k in set(ma) | set(mb) if ma.get(k) != mb.get(k))
            diffs.append(f'{law} {hz} Hz: metrics.json {keys}')
    return diffs


def compiled(tree: Path) -> str:
    """How many of the tree's package modules have a current .pyc (``make compile``)."""
    import importlib.util
    sources = [f for top in ('p15035_autopilot', 'msg_adapters')
               for f in (tree / top).rglob('*.py')]
    have = 0
    for f in sources:
        pyc = Path(importlib.util.cache_from_source(str(f)))
        have += pyc.exists() and pyc.stat().st_mtime >= f.stat().st_mtime
    return f'{have}/{len(sources)} modules compiled'


def _load() -> str:
    return ' '.join(f'{v:.2f}' for v in os.getloadavg())


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument('--runs', type=int, default=5, help='runs per tree (default 5)')
    p.add_argument('--revision', default=None, help='alternate with this git revision')
    p.add_argument('--equal', default=None, metavar='REV',
                   help='check that the flights of REV and this tree are equal')
    add_results_option(p)
    args = p.parse_args(argv)
    if args.runs < 1:
        print('--runs must be >= 1', file=sys.stderr)
        return 2
    lines, rc = [], 0
    with tempfile.TemporaryDirectory(prefix='p15035-fly-wall-') as tmp:
        tmp = Path(tmp)
        trees = {'this': ROOT}
        for rev in {r for r in (args.revision, args.equal) if r}:
            (tmp / rev).mkdir()
            trees[rev] = export(rev, tmp / rev)
        load0 = _load()
        walls: dict = {}
        cpus: dict = {}
        names = ['this'] + ([args.revision] if args.revision else [])
        for i in range(args.runs):
            for name in names:
                wall, cpu = total_wall(trees[name], tmp / f'out-{i}')
                walls.setdefault(name, []).append(wall)
                cpus.setdefault(name, []).append(cpu)
        load1 = _load()
        med = statistics.median
        for name in names:
            w, c = walls[name], cpus[name]
            lines.append(f'- {name} ({compiled(trees[name])}): wall min {min(w):.3f} s, '
                         f'median {med(w):.3f} s; CPU min {min(c):.3f} s, median '
                         f'{med(c):.3f} s ({len(w)} runs)')
        if args.revision:
            other = args.revision
            lines.append(f'- median ratio this / {other}: wall '
                         f'{med(walls["this"]) / med(walls[other]):.2f}, CPU '
                         f'{med(cpus["this"]) / med(cpus[other]):.2f}')
        lines.append(f'- load (1, 5, 15 min) {load0} -> {load1}')
        wall, phases = split(tmp / 'split')
        lines.append(f'- split of one run in this tree ({wall:.3f} s wall, load {_load()}): '
                     + ', '.join(f'{k} {v:.3f}' for k, v in phases.items()))
        if args.equal:
            diffs = equal(trees[args.equal], tmp / 'equal')
            cases = ', '.join(f'{law} {hz} Hz' for law, hz in EQUAL_CASES)
            lines.append(f'- flights against {args.equal} ({cases}; light, seed 1, '
                         f'square:15:20, 120 s): '
                         + ('equal (CSV and prior model byte for byte, metrics but wall '
                            'time)' if not diffs else 'DIFFERENT: ' + '; '.join(diffs)))
            rc = 1 if diffs else 0
    text = '\n'.join(lines)
    print(text)
    update_results('(u) fly wall time (issue 19)',
                   f'`python bench/fly_wall.py {" ".join(argv or sys.argv[1:])}`: '
                   f'`p15035 {" ".join(ARGV)} --out DIR`\n\n{text}',
                   update=args.update_results)
    return rc


if __name__ == '__main__':
    sys.exit(main())

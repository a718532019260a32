"""identify -> design -> fly at 5 Hz in this tree against another revision (issue 21).

Usage::

    .venv/bin/python bench/pipeline_equality.py 7207d2f [--laws dsmc,mrsmc,...]
        [--turbulence light,moderate] [--seeds 1] [--tolerance 1e-9]
        [--law-args 'dsmc-kf=--disturbance-var-deg2 0.001'] [--write-reference FILE]

In each tree (this one, and a ``git archive`` of REVISION run with its own PYTHONPATH in
this virtualenv) the integrator's path is run with the commands of docs/flight.md:

1. ``p15035 fly --law pid --excite prbs --duration-s 300`` (the identification flight),
2. ``p15035 identify --log .../trajectory.csv --out model.yaml --json``,
3. every law of both trees: ``p15035 fly --law LAW --model model.yaml --reference
   square:15:20 --turbulence T --seed S --duration-s 120``.

Compared, per item: every number of the identification flight (trajectory.csv and
metrics.json), of identify's report, of the model file (parameter names renamed since
the revision are mapped, bench/equality.py's RENAMED), and of each law's flight; the
worst relative difference |a - b| / max(1, |b|) of each item is printed with the load.
Wall times, paths and keys only one tree has are not compared (the keys are listed).
``--law-args`` adds arguments to a law's flights in this tree (e.g. the disturbance
variance the revision flew with). ``--write-reference FILE`` writes REVISION's
numbers that test/test_pipeline_5hz.py compares with (every number of the reports and
model, every 10th row of each trajectory). Exit 1 if an item exceeds --tolerance.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
from pathlib import Path
import shlex
import subprocess
import sys
import tempfile

from equality import export, RENAMED
import yaml

ROOT = Path(__file__).resolve().parents[1]
IDENT = ('fly', '--law', 'pid', '--excite', 'prbs', '--duration-s', '300')
FLIGHT = ('--reference', 'square:15:20', '--duration-s', '120')
SKIP = {'wall_s', 'real_time_factor', 'trajectory_csv', 'model', 'source', 'plot', 'figures',
        'out', 'params', 'log'}
"""Keys that hold times or paths, not results."""
ROW_STEP = 20
"""Every ROW_STEP-th trajectory row goes into a reference file ..."""
REFERENCE_COLUMNS = ('phi', 'psi', 'dD', 's')
"""... of these columns."""


def _cli(tree: Path) -> str:
    return 'p15035_autopilot.cli'


def _run(tree: Path, argv, stdout=subprocess.DEVNULL) -> str:
    env = {**os.environ, 'PYTHONPATH': str(tree), 'OPENBLAS_NUM_THREADS': '1'}
    proc = subprocess.run([sys.executable, '-m', _cli(tree), *argv], cwd=tree, env=env,
                          stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if proc.returncode != 0:
        raise SystemExit(f'{tree}: p15035 {" ".join(argv)} failed:\n{proc.stderr[-1500:]}')
    return proc.stdout


def laws_of(tree: Path) -> list[str]:
    """Return the law names the tree's ``fly --law`` accepts."""
    out = subprocess.run([sys.executable, '-m', _cli(tree), 'fly', '--help'], cwd=tree,
                         env={**os.environ, 'PYTHONPATH': str(tree)}, capture_output=True,
                         text=True).stdout
    text = ' '.join(out.split())
    start = text.index('--law {') + len('--law {')
    return text[start:text.index('}', start)].split(',')


def leaves(data, prefix='') -> dict:
    """Numbers of a nested mapping/list by path (renamed keys mapped; SKIP left out)."""
    out = {}
    if isinstance(data, dict):
        for k, v in data.items():
            if k in SKIP:
                continue
            out.update(leaves(v, f'{prefix}/{RENAMED.get(k, k)}'))
    elif isinstance(data, (list, tuple)):
        for i, v in enumerate(data):
            out.update(leaves(v, f'{prefix}[{i}]'))
    elif isinstance(data, bool) or data is None:
        out[prefix] = data
    elif isinstance(data, (int, float)):
        out[prefix] = float(data)
    return out


def trajectory(path: Path, step: int = 1, columns=None) -> dict:
    """Columns of a trajectory CSV by name (every ``step``-th row; ``columns`` or all)."""
    with open(path, newline='') as f:
        rows = list(csv.reader(f))
    return {f'csv/{name}': [float(r[i]) for r in rows[1::step]]
            for i, name in enumerate(rows[0]) if columns is None or name in columns}


def pipeline(tree: Path, out: Path, laws, turbulence, seeds, law_args=None,
             step: int = 1, columns=None) -> dict:
    """Run the path in ``tree``; return {item: {path: number or list}}.

    ``step``, ``columns``: the trajectory rows and columns kept (default all).
    """
    law_args = law_args or {}
    items = {}
    ident = out / 'ident'
    _run(tree, [*IDENT, '--out', str(ident), '--no-figures', '--json'])
    items['identification flight'] = {
        **leaves(json.loads((ident / 'metrics.json').read_text())),
        **trajectory(ident / 'trajectory.csv', step, columns)}
    model = out / 'model.yaml'
    report = _run(tree, ['identify', '--log', str(ident / 'trajectory.csv'), '--out',
                         str(model), '--json'], stdout=subprocess.PIPE)
    items['identify report'] = leaves(json.loads(report))
    items['model file'] = leaves(yaml.safe_load(model.read_text()))
    for law in laws:
        for turb in turbulence:
            for seed in seeds:
                d = out / f'{law}-{turb}-{seed}'
                _run(tree, ['fly', '--law', law, '--model', str(model), *FLIGHT,
                            '--turbulence', turb, '--seed', str(seed), '--out', str(d),
                            '--no-figures', *law_args.get(law, ())])
                items[f'{law} {turb} seed {seed}'] = {
                    **leaves(json.loads((d / 'metrics.json').read_text())),
                    **trajectory(d / 'trajectory.csv', step, columns)}
    return items


def _flat(value) -> list:
    return value if isinstance(value, list) else [value]


def _worst(a: dict, b: dict, keys) -> tuple[float, str]:
    worst, where = 0.0, ''
    for key in keys:
        va, vb = _flat(a[key]), _flat(b[key])
        if len(va) != len(vb):
            worst, where = math.inf, f'{key} (length {len(va)} vs {len(vb)})'
            continue
        for x, y in zip(va, vb):
            if x is None or y is None or isinstance(x, bool) or isinstance(y, bool):
                d = 0.0 if x == y else math.inf
            else:
                d = abs(x - y) / max(1.0, abs(y))
                if math.isnan(d):
                    d = 0.0 if math.isnan(x) and math.isnan(y) else math.inf
            if d > worst:
                worst, where = d, key
    return worst, where


def compare(this: dict, other: dict) -> dict:
    """Return the worst relative differences |a - b| / max(1, |b|) of each item.

    {item: (reported numbers' worst, where, trajectory rows' worst, where, keys in one
    tree only)}; only the keys and rows ``other`` has are compared.
    """
    out = {}
    for item, b in other.items():
        a = this.get(item, {})
        common = sorted(set(a) & set(b))
        reported = _worst(a, b, [k for k in common if not k.startswith('csv/')])
        samples = _worst(a, b, [k for k in common if k.startswith('csv/')])
        out[item] = (*reported, *samples, sorted(set(a) ^ set(b)))
    return out


def reference_items(items: dict) -> dict:
    """Thin ``items`` to what a reference file keeps (:data:`ROW_STEP`, columns)."""
    keep = {f'csv/{c}' for c in REFERENCE_COLUMNS}
    return {item: {k: (v[::ROW_STEP] if k in keep else v) for k, v in numbers.items()
                   if not k.startswith('csv/') or k in keep}
            for item, numbers in items.items()}


def _law_args(specs) -> dict:
    out = {}
    for spec in specs:
        law, _, args = spec.partition('=')
        out[law] = shlex.split(args)
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument('revision')
    p.add_argument('--laws', default=None, help='default: every law of both trees')
    p.add_argument('--turbulence', default='light,moderate')
    p.add_argument('--seeds', default='1')
    p.add_argument('--tolerance', type=float, default=1e-9)
    p.add_argument('--law-args', action='append', default=[], metavar="LAW='ARGS'")
    p.add_argument('--write-reference', type=Path, default=None, metavar='FILE')
    p.add_argument('--this', default=None, metavar='REV',
                   help='run "this" side in a git archive of REV instead of this checkout')
    args = p.parse_args(argv)
    turbulence = args.turbulence.split(',')
    seeds = [int(s) for s in args.seeds.split(',')]
    load0 = ' '.join(f'{v:.2f}' for v in os.getloadavg())
    with tempfile.TemporaryDirectory(prefix='p15035-pipeline-') as tmp:
        tmp = Path(tmp)
        (tmp / 'a').mkdir()
        other_tree = export(args.revision, tmp / 'a')
        this_tree = ROOT
        if args.this:
            (tmp / 'b').mkdir()
            this_tree = export(args.this, tmp / 'b')
        common = [law for law in laws_of(other_tree) if law in laws_of(this_tree)]
        laws = args.laws.split(',') if args.laws else common
        other = pipeline(other_tree, tmp / 'other', laws, turbulence, seeds)
        if args.write_reference:
            from p15035_autopilot.system.files import atomic_write
            ref = reference_items(other)
            atomic_write(args.write_reference, json.dumps(
                {'revision': args.revision, 'row_step': ROW_STEP,
                 'columns': list(REFERENCE_COLUMNS), 'laws': laws,
                 'law_args': _law_args(args.law_args),
                 'turbulence': turbulence, 'seeds': seeds,
                 'commands': [' '.join(IDENT), 'identify --log LOG --out MODEL --json',
                              f'fly --law LAW --model MODEL {" ".join(FLIGHT)} '
                              '--turbulence T --seed S'],
                 'items': ref}) + '\n')
            print(f'reference: {args.write_reference}')
        this = pipeline(this_tree, tmp / 'this', laws, turbulence, seeds, _law_args(args.law_args))
    load1 = ' '.join(f'{v:.2f}' for v in os.getloadavg())
    result = compare(this, other)
    worst = 0.0
    print(f'{"item":28s} {"reported numbers":>16s}   {"trajectory rows":>16s}')
    for item, (d, where, dt, where_t, only) in result.items():
        worst = max(worst, d, dt)
        extra = f'; keys in one tree only: {", ".join(only)}' if only else ''
        print(f'{item:28s} {d:16.3g}   {dt:16.3g}   ({where or "-"}; {where_t or "-"}{extra})')
    print(f'against {args.revision}: worst relative difference {worst:.3g} (tolerance '
          f'{args.tolerance:g}); load {load0} -> {load1}')
    return 0 if worst <= args.tolerance else 1


if __name__ == '__main__':
    sys.exit(main())

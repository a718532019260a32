"""Equality of trajectories between this tree and another git revision.

Usage::

    .venv/bin/python bench/equality.py 6df1f34 [--seeds 10] [--steps 300]

Every law of REVISION x 3 estimators (kalman, reconstruct, true) x 5 plants x SEEDS
noise seeds is run with ``simulate`` (one run each) and ``simulate_batch`` (one batch per
law and estimator), in a ``git archive`` of REVISION (a subprocess with its own
PYTHONPATH) and in this tree; phi, psi, dD, dD_demanded, sigma, x and x_hat are
compared. Prints the worst relative difference |a - b| / max(1, |b|) and where it is,
and the machine load. Parameter names that differ between revisions are mapped in
:data:`RENAMED` (old -> new); module paths of the layout before 7207d2f are found too.
Exit 1 if the worst difference exceeds --tolerance (default 1e-9). With
``--update-results`` the section "(l) Equality with another revision" of bench/RESULTS.md
is rewritten (else out/bench/RESULTS.md).
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
import subprocess
import sys
import tarfile
import tempfile

from common import add_results_option, update_results
import numpy as np

ROOT = Path(__file__).resolve().parents[1]

RENAMED = {'q': 'q_per_s', 'pid_kp': 'pid_kp_s', 'pid_kd': 'pid_kd_s2', 'pid_ff': 'pid_ff_s'}
"""Old parameter name -> this tree's (issue 16)."""

ESTIMATORS = ('kalman', 'reconstruct', 'true')
PLANTS = (
    {},
    {'gain_scale': 0.6, 'noise_deg': 0.2},
    {'gain_scale': 1.4, 'pole_scale': 0.8, 'noise_deg': 0.1},
    {'disturbance_deg': 0.5, 'noise_deg': 0.2},
    {'pole_scale': 1.2, 'disturbance_deg': -0.3, 'noise_deg': 0.05},
)
"""The five plants (PlantOptions fields); each also gets SEEDS noise seeds."""

# Run in the tree under test (this file is executed with that tree's PYTHONPATH).
RUNNER = r"""
import importlib, json, os, sys
import numpy as np

TREE = os.path.realpath(sys.argv[2])

def find(*names):
    # Only modules of the tree under test: an editable install of another tree could
    # otherwise answer for a module path this tree does not have.
    for name in names:
        try:
            module = importlib.import_module(name)
        except ImportError:
            continue
        if os.path.realpath(module.__file__).startswith(TREE + os.sep):
            return module
    raise ImportError(f'none of {names} in {TREE}')

ap = find('p15035_autopilot.control.autopilot', 'p15035_autopilot.autopilot')
sim = find('p15035_autopilot.sim.simulation', 'p15035_autopilot.simulation')
batch = find('p15035_autopilot.sim.batch', 'p15035_autopilot.batch')
refs = find('p15035_autopilot.model.references', 'p15035_autopilot.references')
spec = json.loads(sys.argv[1])
renamed = spec['renamed'] if hasattr(ap.AutopilotConfig, 'of') else {}
laws = spec.get('laws') or list(ap.LAWS)
reference = refs.parse_reference('step:10')
out = {}
for law in laws:
    for est in spec['estimators']:
        values = {renamed.get(k, k): v for k, v in {'law': law, 'estimator': est,
                  'elevon_limit_deg': 20.0}.items()}
        if hasattr(ap.AutopilotConfig, 'of'):
            config = ap.AutopilotConfig.of(**values)
        else:
            config = ap.AutopilotConfig(**values)
        options = [sim.PlantOptions(seed=seed, **plant) for plant in spec['plants']
                   for seed in range(spec['seeds'])]
        x0 = [0.5, -0.2, 0.1, 0.0]
        for i, opt in enumerate(options):
            r = sim.simulate(config, steps=spec['steps'], x0=x0, reference=reference,
                             plant=opt)
            key = f'{law}|{est}|simulate|{i}'
            out[key] = np.concatenate([r.phi, r.psi, r.dD, r.dD_demanded, r.s,
                                       np.ravel(r.x), np.ravel(r.x_hat)])
        bp = batch.BatchPlant.from_options(options, steps=spec['steps'], tau_s=config.tau_s,
                                           x0=x0)
        b = batch.simulate_batch(config, bp, steps=spec['steps'], reference=reference,
                                 record=('phi', 'psi', 's', 'dD', 'dD_demanded'),
                                 record_states=True)
        for i in range(len(options)):
            key = f'{law}|{est}|batch|{i}'
            out[key] = np.concatenate([b.phi[i], b.psi[i], b.dD[i], b.dD_demanded[i],
                                       b.s[i], np.ravel(b.x[i]), np.ravel(b.x_hat[i])])
out['__files__'] = np.array([m.__file__ for m in (ap, sim, batch)])
np.savez(spec['out'], **out)
"""


def run_tree(tree: Path, spec: dict, out: Path) -> dict:
    """Run the trajectories in ``tree`` (a source tree); return them by key."""
    import json
    env = dict(os.environ, PYTHONPATH=str(tree), OMP_NUM_THREADS='1',
               OPENBLAS_NUM_THREADS='1')
    spec = dict(spec, out=str(out))
    proc = subprocess.run([sys.executable, '-c', RUNNER, json.dumps(spec), str(tree)], env=env,
                          cwd=str(tree), capture_output=True, text=True)
    if proc.returncode != 0:
        raise SystemExit(f'runs in {tree} failed:\n{proc.stderr.strip()[-2000:]}')
    with np.load(out) as data:
        runs = {k: data[k] for k in data.files if k != '__files__'}
        files = [str(f) for f in data['__files__']]
    root = str(Path(tree).resolve())
    if not all(str(Path(f).resolve()).startswith(root) for f in files):
        raise SystemExit(f'{tree}: the runs used modules of another tree: {files}')
    return runs


def export(revision: str, into: Path) -> Path:
    """Write the tree of ``revision`` into ``into`` (git archive); return it."""
    archive = into / 'tree.tar'
    with open(archive, 'wb') as f:
        proc = subprocess.run(['git', 'archive', '--format=tar', revision], cwd=ROOT,
                              stdout=f, stderr=subprocess.PIPE, text=False)
    if proc.returncode != 0:
        raise SystemExit(f'git archive {revision} failed: '
                         f'{proc.stderr.decode().strip()}')
    tree = into / 'tree'
    with tarfile.open(archive) as t:
        t.extractall(tree, filter='data')
    return tree


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument('revision', help='git revision to compare with (e.g. 6df1f34)')
    p.add_argument('--seeds', type=int, default=10, help='noise seeds per plant (default 10)')
    p.add_argument('--steps', type=int, default=300, help='samples per run (default 300)')
    p.add_argument('--tolerance', type=float, default=1e-9)
    p.add_argument('--changed', default='', metavar='LAW,LAW',
                   help='laws changed on purpose since the revision: their differences are '
                        'printed but do not fail the check')
    add_results_option(p)
    args = p.parse_args(argv)
    if args.seeds < 1 or args.steps < 1:
        print('--seeds and --steps must be >= 1', file=sys.stderr)
        return 2
    spec = {'renamed': RENAMED, 'estimators': list(ESTIMATORS), 'plants': list(PLANTS),
            'seeds': args.seeds, 'steps': args.steps}
    with tempfile.TemporaryDirectory(prefix='p15035-equality-') as tmp:
        tmp = Path(tmp)
        old = run_tree(export(args.revision, tmp), spec, tmp / 'old.npz')
        spec['laws'] = sorted({k.split('|')[0] for k in old})
        new = run_tree(ROOT, spec, tmp / 'new.npz')
    missing = sorted(set(old) - set(new))
    if missing:
        print(f'missing in this tree: {missing[:5]}...', file=sys.stderr)
        return 1
    changed = {law for law in args.changed.split(',') if law}
    worst, where = 0.0, ''
    per_law: dict = {}
    for key, a in old.items():
        b = new[key]
        if a.shape != b.shape:
            print(f'{key}: shapes differ {a.shape} vs {b.shape}', file=sys.stderr)
            return 1
        diff = float(np.max(np.abs(b - a) / np.maximum(1.0, np.abs(a))))
        law = key.split('|')[0]
        per_law[law] = max(per_law.get(law, 0.0), diff)
        if law not in changed and not diff <= worst:
            worst, where = diff, key
    for law, diff in sorted(per_law.items()):
        note = ' (changed on purpose: not judged)' if law in changed else ''
        print(f'{law:10s} worst relative difference {diff:.3g}{note}')
    load = ' '.join(f'{v:.2f}' for v in os.getloadavg())
    what = (f'revision {args.revision}: {len(old)} trajectories ({len(spec["laws"])} laws x '
            f'{len(ESTIMATORS)} estimators x {len(PLANTS)} plants x {args.seeds} seeds, '
            f'simulate and simulate_batch, x and x_hat included), {args.steps} steps')
    verdict = (f'worst relative difference {worst:.3g} at {where or "-"} (tolerance '
               f'{args.tolerance:g}'
               + (f'; not judged: {", ".join(sorted(changed))}' if changed else '')
               + f'); load {load}')
    print(what)
    print(verdict)
    update_results('(l) Equality with another revision',
                   f'`python bench/equality.py {args.revision}`: {what}; {verdict}. Parameter '
                   f'names mapped: {RENAMED}.', update=args.update_results)
    return 0 if worst <= args.tolerance else 1


if __name__ == '__main__':
    sys.exit(main())

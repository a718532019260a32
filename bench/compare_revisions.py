"""Benchmarks (a) and (b) on this tree and on another git revision, in one run.

    .venv/bin/python bench/compare_revisions.py REV [--rounds N] [--runs N]

Checks REV out into a temporary git worktree and times, alternately on both trees (each
measurement in a fresh subprocess of the same interpreter, so that the load of a shared
machine hits both alike), (a) the median of one LateralAutopilot.step per law and (b) the
batch simulator's run-steps/s for Gao DSMC + Kalman, 10 deg step; (c) is (a) on the
thread's CPU clock over blocks of 500 steps (median of blocks), which other processes'
load disturbs less than the wall clock. Prints both, the ratio
new/old, and the median over rounds. A refactor is judged by the ratio, not by absolute
figures (they move with the machine's load).
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
import statistics
import subprocess
import sys
import tempfile

ROOT = Path(__file__).resolve().parent.parent
LAWS = ('dsmc', 'mrsmc', 'dsmc-de', 'pid', 'lqr')

SNIPPET = r"""
import gc, json, sys, time
import numpy as np
from p15035_autopilot.control.autopilot import AutopilotConfig, LateralAutopilot
from p15035_autopilot.sim.batch import BatchPlant, simulate_batch
from p15035_autopilot.model.references import Reference
from p15035_autopilot.sim.simulation import PlantOptions
_config = getattr(AutopilotConfig, 'of', AutopilotConfig)    # flat names (issue 16) or fields
runs, samples = int(sys.argv[1]), int(sys.argv[2])
out = {}
for law in sys.argv[3].split(','):
    ap = LateralAutopilot(_config(law=law, elevon_limit_deg=20.0))
    sim = PlantOptions(noise_deg=0.1, seed=1).build(None, 0.2)
    ref = Reference('square', 10.0, 20.0)
    ys = []
    for k in range(samples):
        y = sim.measure()
        ys.append(y)
        sim.advance(ap.step(y, ref(0.2 * k)).command.dD_deg)
    ap.reset()
    refs = [ref(0.2 * k) for k in range(samples)]
    t = np.empty(samples)
    step, clock = ap.step, time.perf_counter_ns
    gc.disable()
    for k in range(samples):
        t0 = clock()
        step(ys[k], refs[k])
        t[k] = clock() - t0
    # The same steps in blocks of 500, on this thread's CPU clock: time lost to other
    # processes does not count, so the figure moves less with the machine's load.
    blocks, cpu = [], time.thread_time_ns
    for b in range(0, samples - 499, 500):
        ap.reset()
        t0 = cpu()
        for k in range(b, b + 500):
            step(ys[k], refs[k])
        blocks.append((cpu() - t0) / 500.0)
    gc.enable()
    out['a_' + law] = float(np.median(t)) / 1000.0
    out['c_' + law] = float(np.median(blocks)) / 1000.0
cfg = _config(law='dsmc', elevon_limit_deg=20.0)
plant = BatchPlant.from_options([PlantOptions()] * runs, steps=300, tau_s=0.2)
best = 0.0
for _ in range(3):
    t0 = time.perf_counter()
    simulate_batch(cfg, plant, steps=300, reference=Reference('step', 10.0), record=('phi', 'dD'))
    best = max(best, runs * 300 / (time.perf_counter() - t0))
out['b_dsmc'] = best
print(json.dumps(out))
"""


def measure(tree: Path, runs: int, samples: int) -> dict:
    env = dict(os.environ, PYTHONPATH=str(tree), OPENBLAS_NUM_THREADS='1')
    for v in ('OPENBLAS_CORETYPE', 'OPENBLAS_L2_SIZE'):
        env.pop(v, None)
    done = subprocess.run([sys.executable, '-c', SNIPPET, str(runs), str(samples),
                           ','.join(LAWS)], cwd=tree, env=env, capture_output=True,
                          text=True, check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument('rev', help='git revision to compare with (e.g. HEAD~3 or a hash)')
    p.add_argument('--rounds', type=int, default=5)
    p.add_argument('--runs', type=int, default=5000, help='batch runs (b)')
    p.add_argument('--samples', type=int, default=20000, help='timed steps per law (a)')
    args = p.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        old = Path(tmp) / 'old'
        subprocess.run(['git', '-C', str(ROOT), 'worktree', 'add', '--detach', '-q', str(old),
                        args.rev], check=True)
        try:
            results = {'new': [], 'old': []}
            for i in range(args.rounds):
                for name, tree in (('new', ROOT), ('old', old))[::1 if i % 2 == 0 else -1]:
                    results[name].append(measure(tree, args.runs, args.samples))
        finally:
            subprocess.run(['git', '-C', str(ROOT), 'worktree', 'remove', '--force',
                            str(old)], check=False)
    print(f'{args.rounds} alternating rounds, this tree vs {args.rev} '
          f'(load average now {os.getloadavg()[0]:.2f})')
    print(f'{"benchmark":24s} {"new":>10s} {"old":>10s}  speed new/old: median of rounds, '
          'best round (the best is least disturbed by other load)')
    for key in results['new'][0]:
        latency = key.startswith(('a_', 'c_'))
        pick = min if latency else max
        new = statistics.median(r[key] for r in results['new'])
        old = statistics.median(r[key] for r in results['old'])
        new_best = pick(r[key] for r in results['new'])
        old_best = pick(r[key] for r in results['old'])
        unit = ('us/step' if key.startswith('a_') else 'us CPU/step') if latency else 'run-st/s'
        if latency:
            speed = (old / new, old_best / new_best)
        else:
            speed = (new / old, new_best / old_best)
        print(f'{key + " [" + unit + "]":24s} {new:10.3g} {old:10.3g}  {speed[0]:.3f}, '
              f'{speed[1]:.3f}')
    return 0


if __name__ == '__main__':
    sys.exit(main())

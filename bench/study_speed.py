"""Study at the speed of its kernel: study total, kernel alone, numpy floor, and their ratios.

    .venv/bin/python bench/study_speed.py [--runs 100000] [--law pid] [--chunk-runs N]
                                          [--update]

On the robust scenario with the shipped tuned parameters (the study's own case):

- **study**: ``montecarlo()`` as ``p15035 montecarlo`` runs it in one process (draws,
  plant construction, simulation, metrics, runs.csv, summary.md; no figures);
- **kernel**: ``simulate_batch`` alone on the same chunks of plants (built outside the
  timer), recording the signals the metrics read;
- **floor**: a minimal numpy loop doing the same closed-loop update at the same width
  (PID only): the fused estimator/law product, the PID arithmetic, the mixer clamp and
  the companion-form plant, every operation written ``out=`` into preallocated rows.

Targets (issue 19): study : kernel <= 2, kernel : floor <= 3. The machine is shared:
the load average is printed before and after (``os.getloadavg()``); each part is timed
``--repeat`` times alternately and the best is kept.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
import tempfile
import time

os.environ.setdefault('OPENBLAS_NUM_THREADS', '1')   # as the p15035 command (before numpy)

from common import update_results, verdict  # noqa: E402
import numpy as np  # noqa: E402
from p15035_autopilot.control.autopilot import LateralAutopilot  # noqa: E402
from p15035_autopilot.params.files import load_params  # noqa: E402
from p15035_autopilot.sim import batch  # noqa: E402
from p15035_autopilot.sim.scenarios import load_scenario  # noqa: E402
from p15035_autopilot.study.montecarlo import (  # noqa: E402
    BATCH_ALIGN, batch_plants, chunk_bounds, DEFAULT_CHUNK_RUNS, montecarlo, study_configs)

ROOT = Path(__file__).resolve().parents[1]
ROBUST = ROOT / 'config' / 'scenarios' / 'robust.yaml'
TUNED = ROOT / 'config' / 'tuned' / 'robust'
RECORD = ('phi', 's', 'dD', 'dD_demanded')


def _load() -> str:
    return '/'.join(f'{v:.1f}' for v in os.getloadavg())


def study_s(sc, law, params, runs, chunk_runs, jobs: int = 1) -> float:
    """Wall and CPU [s] of the study (CPU: this process and its waited local workers)."""
    with tempfile.TemporaryDirectory() as tmp:
        t0, c0 = time.perf_counter(), _cpu()
        montecarlo(sc, runs, (law,), tmp, params=params, figures=False, chunk_runs=chunk_runs,
                   jobs=jobs)
        return time.perf_counter() - t0, _cpu() - c0


def _cpu() -> float:
    import resource
    own = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def _chunks(sc, config, runs, chunk_runs):
    for a, b in chunk_bounds(runs, chunk_runs):
        padded = -(-(b - a) // BATCH_ALIGN) * BATCH_ALIGN
        yield batch_plants(sc, sc.draw(padded, a), config.tau_s)


def kernel_s(sc, config, runs, chunk_runs) -> float:
    total = cpu = 0.0
    for plant in _chunks(sc, config, runs, chunk_runs):
        t0, c0 = time.perf_counter(), time.process_time()
        batch.simulate_batch(config, plant, steps=sc.steps, reference=sc.reference,
                             record=RECORD)
        total += time.perf_counter() - t0
        cpu += time.process_time() - c0
    return total, cpu


def floor_s(sc, config, runs, chunk_runs, keep: list | None = None) -> float:
    """Time the PID closed loop written minimal: one product and out= arithmetic per step."""
    single = LateralAutopilot(config)
    law = single.law
    total = cpu = 0.0
    steps = sc.steps
    r_all = np.array([sc.reference(k * config.tau_s) for k in range(steps)])
    g, tau = law.gains, law.tau_s
    tc, kp, ki, kd, ff = (g.pid_time_constant_s, g.pid_kp_s, g.pid_ki, g.pid_kd_s2, g.pid_ff_s)
    lim, ilim = g.pid_max_rate_deg_s, g.pid_integrator_limit_deg
    ulim = 2.0 * single.mixer.limit_deg
    for plant in _chunks(sc, config, runs, chunk_runs):
        R, n = plant.x0.shape
        ctl = batch._Controller(single.estimator, law, R)
        M, (m, _, p, nt, width) = ctl.M, ctl.sizes
        noise = np.ascontiguousarray(plant.noise_deg.transpose(1, 2, 0))
        dist = np.ascontiguousarray(plant.disturbance_deg.T)
        a = np.ascontiguousarray(plant.A[:, 0, :].T)
        b1 = plant.b[:, 0].copy()
        v = np.zeros((steps + n, R))
        v[steps:] = plant.x0.T
        z, out = np.zeros((width, R)), np.empty((M.shape[0], R))
        rec = {name: np.empty((steps, R)) for name in RECORD}
        mem = z[3 + nt:3 + nt + p]          # integrator, u(k-1), err(k-1), sat_dir, started
        integ, sat = mem[0], mem[3]
        t1, t2, t3, err = np.empty(R), np.empty(R), np.empty(R), np.empty(R)
        frozen, small = np.empty(R, dtype=bool), np.empty(R, dtype=bool)
        ri = 3 + nt + p
        t0, c0 = time.perf_counter(), time.process_time()
        for k in range(steps):
            x = v[steps - k:steps - k + n]
            r = r_all[k]
            np.matmul(plant.C, x, out=z[1:3])
            rec['phi'][k] = z[1]
            z[1:3] += noise[k]
            z[ri] = r
            np.matmul(M, z, out=out)
            phi, rate = out[m + 3], out[m + 4]
            np.subtract(r, phi, out=t1)                      # rate demand
            t1 /= tc
            np.clip(t1, -lim, lim, out=t1)
            np.subtract(t1, rate, out=err)
            np.multiply(err, ki * tau, out=t2)               # integrator step, frozen
            np.multiply(sat, t2, out=t3)                     # into a saturation
            np.greater(t3, 0.0, out=frozen)
            t2 += integ
            np.clip(t2, -ilim, ilim, out=t2)
            np.copyto(integ, t2, where=~frozen)
            np.subtract(err, mem[2], out=t2)                 # derivative
            t2 *= mem[4] * kd / tau
            np.multiply(t1, ff, out=t1)
            t1 += integ
            t1 += t2
            np.multiply(err, kp, out=t2)
            t1 += t2
            rec['dD_demanded'][k] = t1
            np.clip(t1, -ulim, ulim, out=z[0])               # mixer: u(k)
            rec['dD'][k] = z[0]
            rec['s'][k] = out[m]
            mem[1] = z[0]
            mem[2] = err
            np.subtract(t1, z[0], out=t3)                    # saturation direction
            np.less_equal(np.abs(t3, out=t2), 1e-12, out=small)
            np.sign(t3, out=sat)
            sat[small] = 0.0
            mem[4] = 1.0
            z[width - m:] = out[:m]                          # e(k) for the next step
            new = v[steps - k - 1]                           # plant: companion row
            np.einsum('ir,ir->r', a, x, out=new)
            np.add(z[0], dist[k], out=t2)
            t2 *= b1
            new += t2
        total += time.perf_counter() - t0
        cpu += time.process_time() - c0
        if keep is not None:
            keep.append(rec)
    return total, cpu


def floor_difference(sc, config) -> float:
    """Return max |dD| between the floor and simulate_batch on 64 runs (the same loop?)."""
    plant = next(_chunks(sc, config, 64, 64))
    res = batch.simulate_batch(config, plant, steps=sc.steps, reference=sc.reference,
                               record=RECORD)
    kept: list = []
    floor_s(sc, config, 64, 64, kept)
    return max(float(np.max(np.abs(kept[0][k].T - getattr(res, k)))) for k in RECORD)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument('--runs', type=int, default=100_000)
    p.add_argument('--law', default='pid')
    p.add_argument('--chunk-runs', type=int, default=DEFAULT_CHUNK_RUNS)
    p.add_argument('--repeat', type=int, default=1)
    p.add_argument('--jobs', type=int, default=2,
                   help='also time the study on this many local processes (0: no)')
    p.add_argument('--update', action='store_true', help='write bench/RESULTS.md')
    args = p.parse_args()
    sc = load_scenario(ROBUST)
    params, _ = load_params(TUNED, (args.law,))
    config = study_configs(sc, (args.law,), params)[args.law]
    load0 = _load()
    parts = {'study': lambda: study_s(sc, args.law, params, args.runs, args.chunk_runs),
             'kernel': lambda: kernel_s(sc, config, args.runs, args.chunk_runs)}
    if args.law == 'pid':
        parts['floor'] = lambda: floor_s(sc, config, args.runs, args.chunk_runs)
    if args.jobs > 1:
        parts['jobs'] = lambda: study_s(sc, args.law, params, args.runs, args.chunk_runs,
                                        args.jobs)
    best = {name: (np.inf, np.inf) for name in ('study', 'kernel', 'floor', 'jobs')}
    for _ in range(args.repeat):                     # alternated, best of each kept
        for name, run in parts.items():
            wall, cpu = run()
            best[name] = (min(best[name][0], wall), min(best[name][1], cpu))
    load1 = _load()
    diff = floor_difference(sc, config) if args.law == 'pid' else float('nan')
    (sw, sc_), (kw, kc), (fw, fc) = best['study'], best['kernel'], best['floor']
    lines = [f'{args.runs} runs x {sc.steps} steps, law {args.law}, chunks of '
             f'{args.chunk_runs}; load (1/5/15 min) {load0} -> {load1}',
             '                  wall [s]   CPU [s]   CPU per run [us]',
             f'study total     {sw:9.2f} {sc_:9.2f} {sc_ / args.runs * 1e6:10.1f}',
             f'kernel alone    {kw:9.2f} {kc:9.2f} {kc / args.runs * 1e6:10.1f}',
             f'numpy floor     {fw:9.2f} {fc:9.2f} {fc / args.runs * 1e6:10.1f}'
             f'   (same signals as the kernel to {diff:.1e} deg)',
             f'study : kernel   wall {sw / kw:5.2f}  CPU {sc_ / kc:5.2f}   target <= 2: '
             f'{verdict(sc_ / kc <= 2 and sw / kw <= 2)}',
             f'kernel : floor   wall {kw / fw:5.2f}  CPU {kc / fc:5.2f}   target <= 3: '
             f'{verdict(kc / fc <= 3 and kw / fw <= 3)}',
             f'study : floor    wall {sw / fw:5.2f}  CPU {sc_ / fc:5.2f}']
    if args.jobs > 1:
        jw, jc = best['jobs']
        lines.append(f'study, --jobs {args.jobs} on {os.cpu_count()} CPUs: {jw:.2f} s wall, '
                     f'{jc:.2f} s CPU ({sw / jw:.2f}x the one-process wall)')
    print('\n'.join(lines))
    if args.update:
        update_results('(s) Study speed', '```\n' + '\n'.join(lines) + '\n```')


if __name__ == '__main__':
    main()

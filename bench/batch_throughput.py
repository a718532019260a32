"""(b) Batch-simulator throughput in run-steps per second, beside python-control.

    .venv/bin/python bench/batch_throughput.py [--runs N] [--steps K] [--repeats M]

The same closed loop (Gao DSMC on the steady-state Kalman estimate, printed plant,
+-20 deg surface limits, 10 deg roll step) is simulated
- by :func:`p15035_autopilot.sim.batch.simulate_batch` for N runs at once (controller design
  included in the timed call), and
- by python-control: the loop as one discrete ``control.nlsys`` (state = plant x and
  Kalman prior; update function = measure, estimate, law, mix, advance), simulated with
  ``control.input_output_response`` for one run (run-steps/s do not depend on N there),
  twice: with the update function written out in numpy as the formulas read, and with
  the linear algebra folded into fixed matrices beforehand (one matrix-vector product per
  step), the faster way a python-control user could write it.
All trajectories are checked to agree before timing. Each is timed M times, alternating;
the medians are reported (and the best). Targets: >= 1e7 run-steps/s and >= 1000 x
python-control.

Environment (this command only): OPENBLAS_CORETYPE and OPENBLAS_L2_SIZE are dropped if
set (they slow numpy on some processors), and BLAS runs one thread unless
OPENBLAS_NUM_THREADS says otherwise: the batch products are (7 x 9) @ (9 x N), and on a
shared 2-core machine a second BLAS thread mostly spins.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

DROPPED = [v for v in ('OPENBLAS_CORETYPE', 'OPENBLAS_L2_SIZE')
           if os.environ.pop(v, None) is not None]
os.environ.setdefault('OPENBLAS_NUM_THREADS', '1')

from common import add_results_option, update_results, verdict  # noqa: E402
import numpy as np  # noqa: E402
from p15035_autopilot.control.autopilot import AutopilotConfig, LateralAutopilot  # noqa: E402
from p15035_autopilot.model.references import Reference  # noqa: E402
from p15035_autopilot.sim.batch import BatchPlant, simulate_batch  # noqa: E402
from p15035_autopilot.sim.simulation import PlantOptions  # noqa: E402

TARGET_RATE, TARGET_RATIO = 1e7, 1000.0
CONFIG = AutopilotConfig.of(law='dsmc', elevon_limit_deg=20.0)
REF_DEG = 10.0
DEFAULT_RUNS = 5000      # rows of 40 kB: the working set stays in a 2 MB L2


def python_control_loop():
    """Build the closed loop as a python-control discrete nonlinear system.

    Its input is the roll command.
    """
    import control
    ap = LateralAutopilot(CONFIG)
    est, law, model = ap.estimator, ap.law, ap.model
    A, b, C = model.A, model.b, model.C
    L, Aa, ba, Ca, n = est.gain, est.A, est.b, est.C, model.n
    lim = CONFIG.elevon_limit_deg
    cA = law.c @ law.A
    rl = law.reaching
    ss_phi = float(C[0] @ law.steady_state_gain)

    def command(x, prior, r):
        post = prior + L @ (C @ x - Ca @ prior)
        u_ss = r / ss_phi
        e = post[:n] - law.steady_state_gain * u_ss
        s = law.c @ e
        u = u_ss - (cA @ e - s + rl.q * rl.tau_s * s + rl.eps * rl.tau_s * np.sign(s)) / law.cb
        left = min(max(0.5 * u, -lim), lim)
        right = min(max(-0.5 * u, -lim), lim)
        return post, left - right

    def update(t, z, u_in, params):
        x, prior = z[:n], z[n:]
        post, u = command(x, prior, u_in[0])
        return np.concatenate([A @ x + b * u, Aa @ post + ba * u])

    def output(t, z, u_in, params):
        return C[:1] @ z[:n]

    return control.nlsys(update, output, states=n + Aa.shape[0], inputs=1, outputs=1,
                         dt=CONFIG.tau_s, name='dsmc_loop')


def python_control_loop_fused():
    """Build the same closed loop with the linear algebra folded into fixed matrices.

    State z = [x (plant), prior (Kalman)]. One matrix-vector product per step gives the
    Kalman estimate's surface value s, the linear part of (19) and the next state
    without the input; the rest is the sgn, the mixer and one multiply-add. This is how a
    python-control user who cares about speed would write the update function.
    """
    import control
    ap = LateralAutopilot(CONFIG)
    est, law, model = ap.estimator, ap.law, ap.model
    A, b, C = model.A, model.b, model.C
    L, Aa, ba, Ca, n = est.gain, est.A, est.b, est.C, model.n
    m = Aa.shape[0]
    lim = CONFIG.elevon_limit_deg
    # post = [L C, I - L Ca] z, then s and u_lin from post[:n] (see DSMC Notes).
    P = np.hstack([L @ C, np.eye(m) - L @ Ca])
    lin = law.rows                       # [s, phi_ref, psi_ref, u_lin] over [x; r]
    s_x, u_x = lin.block('x')[lin.index('sigma')], lin.block('x')[lin.index('u_linear')]
    s_r, u_r = lin.block('r')[lin.index('sigma'), 0], lin.block('r')[lin.index('u_linear'), 0]
    rows = np.vstack([s_x @ P[:n], u_x @ P[:n], np.block([[A, np.zeros((n, m))], [Aa @ P]])])
    q = np.concatenate([b, ba])
    u_sgn = law.reaching.eps * law.reaching.tau_s / law.cb

    def update(t, z, u_in, params):
        r = u_in[0]
        w = rows @ z
        s = w[0] + s_r * r
        u = w[1] + u_r * r - u_sgn * np.sign(s)
        left = min(max(0.5 * u, -lim), lim)
        right = min(max(-0.5 * u, -lim), lim)
        return w[2:] + q * (left - right)

    def output(t, z, u_in, params):
        return C[:1] @ z[:n]

    return control.nlsys(update, output, states=n + m, inputs=1, outputs=1,
                         dt=CONFIG.tau_s, name='dsmc_loop_fused')


def run_python_control(steps: int, fused: bool = False) -> tuple[np.ndarray, float]:
    import control
    sys = python_control_loop_fused() if fused else python_control_loop()
    T = np.arange(steps) * CONFIG.tau_s
    U = np.full((1, steps), REF_DEG)
    t0 = time.perf_counter()
    resp = control.input_output_response(sys, T, U, X0=np.zeros(sys.nstates))
    return np.asarray(resp.outputs).reshape(-1), time.perf_counter() - t0


def run_batch(runs: int, steps: int) -> tuple[np.ndarray, float]:
    plant = BatchPlant.from_options([PlantOptions()] * runs, steps=steps, tau_s=CONFIG.tau_s)
    t0 = time.perf_counter()
    res = simulate_batch(CONFIG, plant, steps=steps, reference=Reference('step', REF_DEG),
                         record=('phi', 'dD'))
    return res.phi, time.perf_counter() - t0


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_results_option(p)
    p.add_argument('--runs', type=int, default=DEFAULT_RUNS)
    p.add_argument('--steps', type=int, default=300)
    p.add_argument('--repeats', type=int, default=21)
    args = p.parse_args()
    phi_pc, _ = run_python_control(args.steps)
    phi_fused, _ = run_python_control(args.steps, fused=True)
    phi_b, _ = run_batch(4, args.steps)
    agree = max(float(np.max(np.abs(phi_pc - phi_fused))),
                float(np.max(np.abs(phi_pc - phi_b[0]))))
    print(f'python-control (both) and batch trajectories agree to {agree:.2e} deg')
    load = os.getloadavg()[0]
    times = {'pc': [], 'fused': [], 'batch': []}
    for _ in range(args.repeats):
        times['pc'].append(run_python_control(args.steps)[1])
        times['fused'].append(run_python_control(args.steps, fused=True)[1])
        times['batch'].append(run_batch(args.runs, args.steps)[1])
    load = max(load, os.getloadavg()[0])
    work = {'pc': args.steps, 'fused': args.steps, 'batch': args.runs * args.steps}
    rate = {k: work[k] / statistics.median(v) for k, v in times.items()}
    best = {k: work[k] / min(v) for k, v in times.items()}
    ratio = {k: rate['batch'] / rate[k] for k in ('pc', 'fused')}
    ok_rate = rate['batch'] >= TARGET_RATE
    print(f'batch                 {rate["batch"]:10.3g} run-steps/s median, {best["batch"]:.3g} '
          f'best ({args.runs} runs x {args.steps} steps, {args.repeats} repeats)  '
          f'target >= {TARGET_RATE:g}: {verdict(ok_rate)}')
    for k, label in (('pc', 'python-control'), ('fused', 'python-control fused')):
        print(f'{label:21s} {rate[k]:10.3g} run-steps/s median, {best[k]:.3g} best; '
              f'ratio {ratio[k]:.3g} x  target >= {TARGET_RATIO:g}: '
              f'{verdict(ratio[k] >= TARGET_RATIO)}')
    print(f'load average (1 min) up to {load:.2f} during the run')
    env = ', '.join(f'{v} unset' for v in DROPPED) or 'OPENBLAS_CORETYPE/L2_SIZE not set'
    body = [f'Closed loop DSMC + Kalman + mixer, printed plant, 10 deg step; '
            f'`python bench/batch_throughput.py --runs {args.runs} --steps {args.steps}`. '
            f'python-control {__import__("control").__version__} simulates the same loop as '
            f'one `nlsys`, with the update function written out in numpy as the formulas '
            f'read ("as written") and with the algebra folded into fixed matrices (one '
            f'matrix-vector product per step, "fused"); all trajectories agree to '
            f'{agree:.1e} deg. Medians of {args.repeats} alternating repeats (best in '
            f'brackets); batch timing includes the controller design. BLAS threads: '
            f'{os.environ["OPENBLAS_NUM_THREADS"]}; {env}; load average up to {load:.2f} '
            f'(the machine is shared).', '',
            '| simulator | run-steps/s | ratio | target | verdict |',
            '| --- | --- | --- | --- | --- |',
            f'| batch ({args.runs} runs) | {rate["batch"]:.3g} ({best["batch"]:.3g}) | — | '
            f'>= {TARGET_RATE:.0e} run-steps/s | {verdict(ok_rate)} |']
    for k, label in (('pc', 'as written'), ('fused', 'fused')):
        body.append(f'| python-control nlsys + input_output_response, {label} | '
                    f'{rate[k]:.3g} ({best[k]:.3g}) | {ratio[k]:.3g} x | >= {TARGET_RATIO:g} x '
                    f'| {verdict(ratio[k] >= TARGET_RATIO)} |')
    update_results('(b) Batch throughput against python-control', '\n'.join(body),
                   update=args.update_results)


if __name__ == '__main__':
    main()

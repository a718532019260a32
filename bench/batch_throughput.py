"""(b) Batch-simulator throughput in run-steps per second, beside python-control.

    .venv/bin/python bench/batch_throughput.py [--runs N] [--steps K]

The same closed loop (Gao DSMC on the steady-state Kalman estimate, printed plant,
+-20 deg surface limits, 10 deg roll step) is simulated
- by :func:`p15035_autopilot.batch.simulate_batch` for N runs at once, and
- by python-control: the loop as one discrete ``control.nlsys`` (state = plant x and
  Kalman prior; update function = measure, estimate, law, mix, advance), simulated with
  ``control.input_output_response`` for one run (run-steps/s do not depend on N there).
Both trajectories are checked to agree before timing. Targets: >= 1e7 run-steps/s and
>= 1000 x python-control.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from common import update_results, verdict
from p15035_autopilot.autopilot import AutopilotConfig, LateralAutopilot
from p15035_autopilot.batch import BatchPlant, simulate_batch
from p15035_autopilot.references import Reference
from p15035_autopilot.simulation import PlantOptions

TARGET_RATE, TARGET_RATIO = 1e7, 1000.0
CONFIG = AutopilotConfig(law='dsmc', elevon_limit_deg=20.0)
REF_DEG = 10.0


def python_control_loop():
    """The closed loop as a python-control discrete nonlinear system (input: roll command)."""
    import control
    ap = LateralAutopilot(CONFIG)
    est, law, model = ap.estimator, ap.law, ap.model
    A, b, C = model.A, model.b, model.C
    L, Aa, ba, Ca, n = est.gain, est._A, est._b, est._C, model.n
    lim = CONFIG.elevon_limit_deg
    cA = law.c @ law.A
    rl = law.reaching
    ss_phi = float(C[0] @ law._gain)

    def command(x, prior, r):
        post = prior + L @ (C @ x - Ca @ prior)
        u_ss = r / ss_phi
        e = post[:n] - law._gain * u_ss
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


def run_python_control(steps: int) -> tuple[np.ndarray, float]:
    import control
    sys = python_control_loop()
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
    p.add_argument('--runs', type=int, default=20000)
    p.add_argument('--steps', type=int, default=300)
    args = p.parse_args()
    phi_pc, _ = run_python_control(args.steps)
    phi_b, _ = run_batch(4, args.steps)
    agree = float(np.max(np.abs(phi_pc - phi_b[0])))
    print(f'python-control and batch trajectories agree to {agree:.2e} deg')
    pc_times = [run_python_control(args.steps)[1] for _ in range(3)]
    pc_rate = args.steps / min(pc_times)
    b_times = [run_batch(args.runs, args.steps)[1] for _ in range(3)]
    b_rate = args.runs * args.steps / min(b_times)
    ratio = b_rate / pc_rate
    print(f'batch           {b_rate:12.4g} run-steps/s ({args.runs} runs x {args.steps} steps, '
          f'best of 3: {min(b_times):.3f} s)  target >= {TARGET_RATE:g}: '
          f'{verdict(b_rate >= TARGET_RATE)}')
    print(f'python-control  {pc_rate:12.4g} run-steps/s (nlsys + input_output_response, '
          f'{args.steps} steps: {min(pc_times):.3f} s)')
    print(f'ratio           {ratio:12.4g} x  target >= {TARGET_RATIO:g}: '
          f'{verdict(ratio >= TARGET_RATIO)}')
    body = [f'Closed loop DSMC + Kalman + mixer, printed plant, 10 deg step; '
            f'`python bench/batch_throughput.py --runs {args.runs} --steps {args.steps}`. '
            f'python-control {__import__("control").__version__} simulates the same loop as '
            f'one `nlsys` (trajectories agree to {agree:.1e} deg).', '',
            '| simulator | run-steps/s | target | verdict |', '| --- | --- | --- | --- |',
            f'| batch ({args.runs} runs) | {b_rate:.3g} | >= {TARGET_RATE:.0e} | '
            f'{verdict(b_rate >= TARGET_RATE)} |',
            f'| python-control nlsys + input_output_response | {pc_rate:.3g} | — | — |',
            f'| ratio | {ratio:.3g} x | >= {TARGET_RATIO:g} x | {verdict(ratio >= TARGET_RATIO)} |']
    update_results('(b) Batch throughput against python-control', '\n'.join(body))


if __name__ == '__main__':
    main()

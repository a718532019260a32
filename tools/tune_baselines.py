"""Tuning procedure of the PID and LQR baselines (documented in pid.py and lqr.py).

On the nominal printed model, default Kalman estimator, 10 deg roll step, 300 samples,
no noise or disturbance: grid search minimising ITAE subject to
- overshoot <= 10 %,
- max |dD| <= 10 deg (actuator budget),
- a 6 dB gain margin: the loop with the elevon effectiveness doubled still settles in the
  2 % band, with overshoot <= 35 %,
- disturbance rejection: with a 0.5 deg constant matched disturbance the steady error is
  <= 0.02 deg by the end of the run.
Prints the best point of each law and its metrics. ``--model FILE`` runs the same
procedure on another design model (plant = design model), e.g. one from p15035 identify.

    .venv/bin/python tools/tune_baselines.py [--model out/model.yaml]
"""

from __future__ import annotations

import argparse
import itertools

import numpy as np

from p15035_autopilot.control.autopilot import AutopilotConfig
from p15035_autopilot.model.references import Reference
from p15035_autopilot.sim.metrics import evaluate
from p15035_autopilot.sim.simulation import PlantOptions, simulate

STEP = Reference('step', 10.0)
STEPS = 300
MAX_DD_DEG = 10.0
MAX_OVERSHOOT_PCT, MAX_OVERSHOOT_X2_PCT = 10.0, 35.0
"""Overshoot limits on the nominal loop and on the loop with the elevon gain doubled."""
"""Actuator budget: a 10 deg step may use at most 10 deg of dD (5 deg per surface)."""
DISTURBANCE_DEG, DISTURBANCE_ERROR_DEG = 0.5, 0.02
"""Integral action must work: a 0.5 deg matched disturbance leaves <= 0.02 deg error."""


def score(config: AutopilotConfig, gain_scale: float = 1.0,
          disturbance_deg: float = 0.0) -> dict:
    r = simulate(config, steps=STEPS, reference=STEP,
                 plant=PlantOptions(model=config.model, gain_scale=gain_scale,
                                    disturbance_deg=disturbance_deg))
    m = evaluate(r.t, r.phi, r.roll_command, r.dD, r.dD_demanded, config.tau_s)
    return {k: float(v[0]) for k, v in m.items()}


def admissible(config: AutopilotConfig) -> tuple[bool, dict]:
    nominal = score(config)
    if not (nominal['overshoot_pct'] <= MAX_OVERSHOOT_PCT
            and np.isfinite(nominal['settling_time_s'])
            and nominal['max_abs_dD_deg'] <= MAX_DD_DEG):
        return False, nominal
    doubled = score(config, gain_scale=2.0)
    ok = (np.isfinite(doubled['settling_time_s'])
          and doubled['overshoot_pct'] <= MAX_OVERSHOOT_X2_PCT)
    if ok:
        disturbed = score(config, disturbance_deg=DISTURBANCE_DEG)
        ok = disturbed['steady_error_deg'] <= DISTURBANCE_ERROR_DEG
    return bool(ok), nominal


def search(grid: dict, base: AutopilotConfig) -> tuple[AutopilotConfig, dict]:
    best = None
    keys = list(grid)
    for values in itertools.product(*grid.values()):
        config = base.with_changes(**dict(zip(keys, values)))
        try:
            ok, m = admissible(config)
        except ValueError:
            continue
        if ok and (best is None or m['itae_deg_s2'] < best[1]['itae_deg_s2']):
            best = (config, m)
    return best


def report(name: str, config: AutopilotConfig, m: dict, keys) -> None:
    print(f'{name}: ' + ', '.join(f'{k} = {getattr(config, k):g}' for k in keys))
    d = score(config, 2.0)
    h = score(config, 0.5)
    w = score(config, disturbance_deg=DISTURBANCE_DEG)
    for label, mm in (('nominal', m), ('gain x2', d), ('gain x0.5', h), ('dist 0.5', w)):
        print(f'  {label:10s} ITAE {mm["itae_deg_s2"]:.3f} deg s^2, settling '
              f'{mm["settling_time_s"]:.1f} s, overshoot {mm["overshoot_pct"]:.2f} %, '
              f'rise {mm["rise_time_s"]:.2f} s, max|dD| {mm["max_abs_dD_deg"]:.2f} deg, '
              f'steady error {mm["steady_error_deg"]:.4f} deg')


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--model', default='printed', help='design (and plant) model')
    model = ap.parse_args(argv).model
    pid_grid = {'pid_time_constant_s': (0.4, 0.5, 0.6, 0.8, 1.0),
                'pid_kp_s': (0.05, 0.1, 0.2, 0.3, 0.5),
                'pid_ki': (0.1, 0.2, 0.3, 0.5, 0.7, 1.0),
                'pid_ff_s': (0.2, 0.3, 0.4, 0.5, 0.6)}
    best = search(pid_grid, AutopilotConfig.of(law='pid', model=model))
    if best is None:
        print('pid: no admissible point in the grid')
    else:
        report('pid', best[0], best[1], pid_grid)
    lqr_grid = {'lqr_q_roll': (0.1, 0.3, 1.0, 3.0, 10.0),
                'lqr_q_int': (1e-3, 3e-3, 1e-2, 3e-2, 0.1),
                'lqr_q_state': (1e-9, 1e-6, 1e-4, 1e-2)}
    best = search(lqr_grid, AutopilotConfig.of(law='lqr', model=model))
    if best is None:
        print('lqr: no admissible point in the grid')
    else:
        report('lqr', best[0], best[1], lqr_grid)


if __name__ == '__main__':
    main()

"""Offline closed loop: plant, estimator, law and mixer at 5 Hz.

At each step k: measure y(k), estimate x_hat(k), compute and mix u(k), apply u(k)
to the plant (no extra sample of delay), x(k+1) = A x(k) + b (u(k) + d(k)).
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..control.autopilot import AutopilotConfig, LateralAutopilot, LAWS, SLIDING_LAWS
from ..laws.dsmc import DSMC, GaoReachingLaw
from ..model.actuators import Actuator  # noqa: F401 (re-exported)
from ..model.disturbances import apply_fault
from ..model.plant_options import PlantOptions
from ..model.references import Reference
from ..model.sensors import Sensor
from ..system.files import atomic_open

DEFAULT_STEPS = 400
DEFAULT_X0 = (10.0, 0.0, 0.0, 0.0)
"""Default initial state for regulation runs: a unit pulse in the internal signal v."""

GAO_LAWS = tuple(name for name, law in LAWS.items() if issubclass(law, DSMC))
"""Laws on Gao's reaching law (17), whose band facts the summary reports."""

CSV_COLUMNS = ('k', 't', 'phi', 'psi', 'phi_ref', 'psi_ref', 'roll_command', 's',
               'dD', 'dL', 'dR')


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """Trajectories of one closed-loop run, degrees throughout."""

    law: str
    config: AutopilotConfig
    t: np.ndarray
    phi: np.ndarray
    psi: np.ndarray
    phi_ref: np.ndarray
    psi_ref: np.ndarray
    roll_command: np.ndarray
    s: np.ndarray
    dD: np.ndarray
    dL: np.ndarray
    dR: np.ndarray
    dD_demanded: np.ndarray
    x: np.ndarray
    x_hat: np.ndarray

    @property
    def steps(self) -> int:
        return self.t.size

    def write_csv(self, path: str | Path) -> Path:
        """Write trajectory.csv (columns :data:`CSV_COLUMNS`, degrees)."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        with atomic_open(path, 'w', newline='') as f:
            w = csv.writer(f)
            w.writerow(CSV_COLUMNS)
            for k in range(self.steps):
                w.writerow([k, f'{self.t[k]:.1f}'] + [repr(float(v[k])) for v in (
                    self.phi, self.psi, self.phi_ref, self.psi_ref, self.roll_command,
                    self.s, self.dD, self.dL, self.dR)])
        return path


def simulate(config: AutopilotConfig, *, steps: int = DEFAULT_STEPS, x0=None,
             reference: Reference | None = None,
             plant: PlantOptions | None = None) -> SimulationResult:
    """Run the closed loop for ``steps`` samples.

    Parameters
    ----------
    config : AutopilotConfig
        Controller (law, estimator, limits).
    steps : int
        Number of samples (tau_s each).
    x0 : array_like, optional
        Initial plant state (zeros by default).
    reference : Reference, optional
        Roll reference (none by default).
    plant : PlantOptions, optional
        Plant model, mismatch, disturbance and noise (nominal by default).
    """
    if steps < 1:
        raise ValueError(f'steps >= 1 failed (steps = {steps})')
    reference = reference or Reference()
    plant_options = plant or PlantOptions(model=config.model)
    autopilot = LateralAutopilot(config)
    sim = plant_options.build(x0, config.tau_s)
    # Plant-side sequences: the same functions feed the batch simulator, run by run.
    sim.disturbance_deg = plant_options.matched_sequence(steps, config.tau_s).__getitem__
    out_dist = plant_options.output_sequence(steps, config.tau_s)
    sensor = Sensor(plant_options.measurement_lags(steps, config.tau_s),
                    plant_options.noise_sequence(steps))
    actuator = plant_options.actuator(config.tau_s)
    fault = plant_options.fault_arrays(steps, config.tau_s)
    n = sim.model.n
    rec = {name: np.zeros(steps) for name in (
        'phi', 'psi', 'phi_ref', 'psi_ref', 'roll_command', 's', 'dD', 'dL', 'dR',
        'dD_demanded')}
    xs, xhs = np.zeros((steps, n)), np.zeros((steps, n))
    t = np.arange(steps) * config.tau_s
    for k in range(steps):
        r = reference(t[k])
        y = sim.true_output()
        if out_dist is not None:
            y = y + np.array([out_dist[k], 0.0])
        phi, psi = y
        out = autopilot.step(sensor.read(k, y), r, x_true=sim.x)
        cmd = out.command
        for name, v in (('phi', phi), ('psi', psi), ('phi_ref', out.reference_outputs[0]),
                        ('psi_ref', out.reference_outputs[1]), ('roll_command', r),
                        ('s', out.sigma), ('dD', cmd.dD_deg), ('dL', cmd.left_deg),
                        ('dR', cmd.right_deg), ('dD_demanded', cmd.demanded_dD_deg)):
            rec[name][k] = v
        xs[k], xhs[k] = sim.x, out.x_hat
        dD = cmd.dD_deg if fault is None else apply_fault(*fault, cmd.left_deg,
                                                          cmd.right_deg, k)
        sim.advance(actuator.apply(dD))
    return SimulationResult(config.law, config, t, x=xs, x_hat=xhs, **rec)


def reaching_step(s: np.ndarray) -> int | None:
    """First step k at which sgn s(k) differs from sgn s(k-1) (None if never)."""
    sign = np.sign(s)
    changed = np.nonzero(sign[1:] != sign[:-1])[0]
    return int(changed[0] + 1) if changed.size else None


def summary(result: SimulationResult) -> dict:
    """Compute the quasi-sliding-mode and tracking figures of a run (degrees, seconds)."""
    cfg = result.config
    s = result.s
    k_reach = reaching_step(s)
    tail = s[-max(2, result.steps // 4):]
    sliding = cfg.law in SLIDING_LAWS
    # Gao's band facts belong to the laws that use the reaching law (17).
    gao = (GaoReachingLaw(cfg.gains.q_per_s, cfg.gains.eps, cfg.tau_s)
           if cfg.law in GAO_LAWS else None)
    tracking = None
    if cfg.law == 'mrsmc':
        tracking = float(np.max(np.abs(result.phi - result.phi_ref)))
    return {
        'law': result.law,
        'estimator': cfg.estimator,
        'model': cfg.model,
        'steps': result.steps,
        'tau': cfg.tau_s,
        **{k: list(v) if isinstance(v, tuple) else v for k, v in cfg.gains.values().items()},
        'qsm_band_theory': gao.band_theory if gao else None,
        'qsm_band_invariant': gao.band_invariant if gao else None,
        'qsm_cycle_theory': 2 * gao.cycle_amplitude if gao else None,
        'qsm_band_measured': float(np.ptp(tail)) if sliding else None,
        'max_abs_s_after_crossing': (float(np.max(np.abs(s[k_reach:])))
                                     if sliding and k_reach is not None else None),
        'reaching_step': k_reach if sliding else None,
        'phi_final_deg': float(result.phi[-1]),
        'psi_final_deg': float(result.psi[-1]),
        'max_abs_tracking_error_deg': tracking,
        'rms_tracking_error_deg': float(np.sqrt(np.mean((result.phi - result.phi_ref) ** 2))),
        'max_abs_dD_deg': float(np.max(np.abs(result.dD))),
        'saturated_fraction': float(np.mean(np.abs(result.dD - result.dD_demanded) > 1e-12)),
    }

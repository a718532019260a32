"""Offline closed loop: plant, estimator, law and mixer at 5 Hz.

At each step k: measure y(k), estimate x_hat(k), compute and mix u(k), apply u(k)
to the plant (no extra sample of delay), x(k+1) = A x(k) + b (u(k) + d(k)).
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
import math
from pathlib import Path

import numpy as np

from .autopilot import AutopilotConfig, LateralAutopilot, LAWS, SLIDING_LAWS
from .dsmc import DSMC, GaoReachingLaw
from .plant import get_model, perturbed, PlantSimulator
from .references import Reference

DEFAULT_STEPS = 400
DEFAULT_X0 = (10.0, 0.0, 0.0, 0.0)
"""Default initial state for regulation runs: a unit pulse in the internal signal v."""

GAO_LAWS = tuple(name for name, law in LAWS.items() if issubclass(law, DSMC))
"""Laws on Gao's reaching law (17), whose band facts the summary reports."""

CSV_COLUMNS = ('k', 't', 'phi', 'psi', 'phi_ref', 'psi_ref', 'roll_command', 's',
               'dD', 'dL', 'dR')


@dataclass(frozen=True)
class PlantOptions:
    """The simulated plant, which may differ from the controller's design model.

    Parameters
    ----------
    model : str
        Plant model name (``printed`` or ``factored``).
    gain_scale, pole_scale : float
        Model mismatch, see :func:`p15035_autopilot.plant.perturbed`.
    disturbance_deg : float
        Constant matched disturbance on dD [deg].
    disturbance_sine_deg, disturbance_period_s : float
        Sinusoidal matched disturbance amplitude [deg] and period [s].
    noise_deg : float
        Output-noise standard deviation on phi and psi [deg].
    seed : int
        Noise seed.
    delay_steps : int
        Extra samples of transport delay between the mixer and the plant (0: a command
        computed from y(k) acts as u(k)); the controller does not know about it.
    rate_limit_deg_s : float
        Rate limit of the elevon difference dD the plant receives [deg/s] (inf: none).
        The surfaces move antisymmetrically about trim, so a per-surface rate limit R
        is a dD rate limit 2R. Applied after the delay; unknown to the controller.
    """

    model: str = 'printed'
    gain_scale: float = 1.0
    pole_scale: float = 1.0
    disturbance_deg: float = 0.0
    disturbance_sine_deg: float = 0.0
    disturbance_period_s: float = 10.0
    noise_deg: float = 0.0
    seed: int = 0
    delay_steps: int = 0
    rate_limit_deg_s: float = math.inf

    def actuator(self, tau_s: float) -> 'Actuator':
        """Return the delay and rate limit between the mixer and the plant."""
        return Actuator(self.delay_steps, self.rate_limit_deg_s, tau_s)

    def build(self, x0, tau_s: float) -> PlantSimulator:
        """Build the plant simulator these options describe."""
        model = perturbed(get_model(self.model), gain_scale=self.gain_scale,
                          pole_scale=self.pole_scale)
        if self.disturbance_sine_deg:
            d0, a, T = self.disturbance_deg, self.disturbance_sine_deg, self.disturbance_period_s

            def disturbance(k: int) -> float:
                return d0 + a * math.sin(2 * math.pi * k * tau_s / T)
        else:
            disturbance = self.disturbance_deg
        return PlantSimulator(model, x0=x0, disturbance_deg=disturbance,
                              noise_deg=self.noise_deg, seed=self.seed)


class Actuator:
    """Transport delay of ``delay_steps`` samples, then a dD rate limit [deg/s].

    Starts at dD = 0 (a delayed command is 0 until the first one arrives).
    """

    def __init__(self, delay_steps: int = 0, rate_limit_deg_s: float = math.inf,
                 tau_s: float = 0.2):
        if int(delay_steps) != delay_steps or delay_steps < 0:
            raise ValueError(f'delay_steps >= 0 (integer) failed (delay_steps = {delay_steps})')
        if not rate_limit_deg_s > 0:
            raise ValueError(f'rate_limit_deg_s > 0 failed (rate_limit_deg_s = '
                             f'{rate_limit_deg_s})')
        self.delay_steps = int(delay_steps)
        self.max_step_deg = rate_limit_deg_s * tau_s
        self.queue = [0.0] * self.delay_steps
        self.output_deg = 0.0

    def apply(self, dD_deg: float) -> float:
        """Return the dD reaching the plant this sample for the mixer output dD_deg."""
        if self.delay_steps:
            self.queue.append(dD_deg)
            dD_deg = self.queue.pop(0)
        if math.isfinite(self.max_step_deg):
            step = min(max(dD_deg - self.output_deg, -self.max_step_deg), self.max_step_deg)
            dD_deg = self.output_deg + step
        self.output_deg = dD_deg
        return dD_deg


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
        with path.open('w', newline='') as f:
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
    actuator = plant_options.actuator(config.tau_s)
    n = sim.model.n
    rec = {name: np.zeros(steps) for name in (
        'phi', 'psi', 'phi_ref', 'psi_ref', 'roll_command', 's', 'dD', 'dL', 'dR',
        'dD_demanded')}
    xs, xhs = np.zeros((steps, n)), np.zeros((steps, n))
    t = np.arange(steps) * config.tau_s
    for k in range(steps):
        r = reference(t[k])
        phi, psi = sim.true_output()
        out = autopilot.step(sim.measure(), r, x_true=sim.x)
        cmd = out.command
        for name, v in (('phi', phi), ('psi', psi), ('phi_ref', out.reference_outputs[0]),
                        ('psi_ref', out.reference_outputs[1]), ('roll_command', r),
                        ('s', out.sigma), ('dD', cmd.dD_deg), ('dL', cmd.left_deg),
                        ('dR', cmd.right_deg), ('dD_demanded', cmd.demanded_dD_deg)):
            rec[name][k] = v
        xs[k], xhs[k] = sim.x, out.x_hat
        sim.advance(actuator.apply(cmd.dD_deg))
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
    gao = GaoReachingLaw(cfg.q, cfg.eps, cfg.tau_s) if cfg.law in GAO_LAWS else None
    tracking = None
    if cfg.law == 'mrsmc':
        tracking = float(np.max(np.abs(result.phi - result.phi_ref)))
    return {
        'law': result.law,
        'estimator': cfg.estimator,
        'model': cfg.model,
        'steps': result.steps,
        'q': cfg.q,
        'eps': cfg.eps,
        'tau': cfg.tau_s,
        'sliding_poles': [float(p) for p in np.real(cfg.sliding_poles)],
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

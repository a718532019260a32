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

from ..control.autopilot import AutopilotConfig, LateralAutopilot, LAWS, SLIDING_LAWS
from ..laws.dsmc import DSMC, GaoReachingLaw
from ..model.disturbances import apply_fault, Fault
from ..model.disturbances import sequence as disturbance_sequence
from ..model.plant import get_model, perturbed, PlantSimulator
from ..model.references import Reference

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
        Model mismatch, see :func:`p15035_autopilot.model.plant.perturbed`.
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
    dead_band_deg : float
        Servo dead band on dD [deg]: the surfaces move only when the command differs from
        their position by more than this (then to the command, rate limited); 0: none.
    turbulence : str
        ``none``, ``light`` or ``moderate``: Dryden lateral turbulence of MIL-F-8785C
        (:mod:`p15035_autopilot.model.turbulence`), drawn from the run's seed.
    turbulence_channel : str
        ``matched`` (side gust as an equivalent dD), ``unmatched`` (roll-rate gust as a
        roll-angle perturbation) or ``both``.
    measurement_delay_s, measurement_jitter_s : float
        The controller reads the outputs of ``measurement_delay_s`` +- U[0,
        ``measurement_jitter_s``] ago (linear interpolation between samples, seeded from
        the run's seed); 0, 0: the current sample. Unknown to the controller.
    disturbances : tuple of Profile
        Disturbance profiles (:mod:`p15035_autopilot.model.disturbances`), added to the
        constant, sine and turbulence on their channel.
    fault : Fault, optional
        One elevon's loss of effectiveness or stuck angle (unknown to the controller).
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
    dead_band_deg: float = 0.0
    turbulence: str = 'none'
    turbulence_channel: str = 'matched'
    measurement_delay_s: float = 0.0
    measurement_jitter_s: float = 0.0
    disturbances: tuple = ()
    fault: Fault | None = None

    def __post_init__(self) -> None:
        from ..model.turbulence import CHANNELS, INTENSITIES_KT
        if self.turbulence not in ('none', *INTENSITIES_KT):
            raise ValueError(f"turbulence {self.turbulence!r}: choose 'none', "
                             f"{', '.join(map(repr, INTENSITIES_KT))}")
        if self.turbulence_channel not in CHANNELS:
            raise ValueError(f'turbulence_channel {self.turbulence_channel!r}: choose one '
                             f'of {CHANNELS}')
        if not self.dead_band_deg >= 0:
            raise ValueError(f'dead_band_deg >= 0 failed (dead_band_deg = '
                             f'{self.dead_band_deg})')
        if not (self.measurement_delay_s >= 0 and self.measurement_jitter_s >= 0
                and self.measurement_jitter_s <= self.measurement_delay_s):
            raise ValueError('0 <= measurement_jitter_s <= measurement_delay_s failed '
                             f'({self.measurement_jitter_s}, {self.measurement_delay_s})')

    def actuator(self, tau_s: float) -> 'Actuator':
        """Return the delay, dead band and rate limit between the mixer and the plant."""
        return Actuator(self.delay_steps, self.rate_limit_deg_s, tau_s, self.dead_band_deg)

    def matched_sequence(self, steps: int, tau_s: float) -> np.ndarray:
        """Return the matched disturbance on dD at every step [deg]: constant + sine + gusts."""
        k = np.arange(steps)
        d = np.full(steps, float(self.disturbance_deg))
        if self.disturbance_sine_deg:
            d = self.disturbance_deg + self.disturbance_sine_deg * np.sin(
                2 * math.pi * k * tau_s / self.disturbance_period_s)
        if self.turbulence != 'none' and self.turbulence_channel in ('matched', 'both'):
            from ..model.turbulence import gusts
            d = d + gusts(self.turbulence, self.seed, steps, tau_s)[0]
        profiles = disturbance_sequence(self.disturbances, 'matched', steps, tau_s)
        return d if profiles is None else d + profiles

    def output_sequence(self, steps: int, tau_s: float) -> np.ndarray | None:
        """Return the unmatched roll-angle perturbation at every step [deg] (None: none)."""
        profiles = disturbance_sequence(self.disturbances, 'unmatched', steps, tau_s)
        if self.turbulence == 'none' or self.turbulence_channel == 'matched':
            return profiles
        from ..model.turbulence import gusts
        out = gusts(self.turbulence, self.seed, steps, tau_s)[1]
        return out if profiles is None else out + profiles

    def fault_arrays(self, steps: int, tau_s: float):
        """Return the fault's per-surface (gain, offset), each (2, steps) (None: no fault)."""
        return None if self.fault is None else self.fault.surface_arrays(steps, tau_s)

    def measurement_lags(self, steps: int, tau_s: float) -> np.ndarray | None:
        """Return the age of the outputs the controller reads at every step [samples] (None: 0).

        ``(delay + jitter * default_rng((seed, 2)).uniform(-1, 1, steps)) / tau_s``.
        """
        if self.measurement_delay_s == 0:
            return None
        u = np.random.default_rng((int(self.seed), 2)).uniform(-1.0, 1.0, steps)
        return (self.measurement_delay_s + self.measurement_jitter_s * u) / tau_s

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
        matched = [p for p in self.disturbances if p.channel == 'matched']
        if matched:
            base = disturbance

            def disturbance(k: int) -> float:
                d = base(k) if callable(base) else base
                return d + sum(p.value(k * tau_s) for p in matched)
        return PlantSimulator(model, x0=x0, disturbance_deg=disturbance,
                              noise_deg=self.noise_deg, seed=self.seed)


class Actuator:
    """Transport delay of ``delay_steps`` samples, a dead band, then a dD rate limit [deg/s].

    Starts at dD = 0 (a delayed command is 0 until the first one arrives). Dead band: a
    command within ``dead_band_deg`` of the current position leaves the surfaces where
    they are; otherwise they move towards it (rate limited).
    """

    def __init__(self, delay_steps: int = 0, rate_limit_deg_s: float = math.inf,
                 tau_s: float = 0.2, dead_band_deg: float = 0.0):
        if int(delay_steps) != delay_steps or delay_steps < 0:
            raise ValueError(f'delay_steps >= 0 (integer) failed (delay_steps = {delay_steps})')
        if not rate_limit_deg_s > 0:
            raise ValueError(f'rate_limit_deg_s > 0 failed (rate_limit_deg_s = '
                             f'{rate_limit_deg_s})')
        self.delay_steps = int(delay_steps)
        if not dead_band_deg >= 0:
            raise ValueError(f'dead_band_deg >= 0 failed (dead_band_deg = {dead_band_deg})')
        self.max_step_deg = rate_limit_deg_s * tau_s
        self.dead_band_deg = float(dead_band_deg)
        self.queue = [0.0] * self.delay_steps
        self.output_deg = 0.0

    def apply(self, dD_deg: float) -> float:
        """Return the dD reaching the plant this sample for the mixer output dD_deg."""
        if self.delay_steps:
            self.queue.append(dD_deg)
            dD_deg = self.queue.pop(0)
        if self.dead_band_deg and abs(dD_deg - self.output_deg) <= self.dead_band_deg:
            dD_deg = self.output_deg
        if math.isfinite(self.max_step_deg):
            step = min(max(dD_deg - self.output_deg, -self.max_step_deg), self.max_step_deg)
            dD_deg = self.output_deg + step
        self.output_deg = dD_deg
        return dD_deg


class Sensor:
    """Outputs as the controller reads them: ``lag`` samples old, linearly interpolated.

    ``read(k, y)`` takes the true output y(k) and returns y(k - lag_k); before the first
    sample the first output is held.
    """

    def __init__(self, lags: np.ndarray | None):
        self.lags = lags
        self.history: list[np.ndarray] = []

    def read(self, k: int, y: np.ndarray) -> np.ndarray:
        if self.lags is None:
            return y
        self.history.append(y)
        lag = self.lags[k]
        i = int(math.floor(lag))
        a = lag - i
        newer = self.history[max(k - i, 0)]
        older = self.history[max(k - i - 1, 0)]
        return (1.0 - a) * newer + a * older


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
    # Plant-side sequences: the same functions feed the batch simulator, run by run.
    sim.disturbance_deg = plant_options.matched_sequence(steps, config.tau_s).__getitem__
    out_dist = plant_options.output_sequence(steps, config.tau_s)
    sensor = Sensor(plant_options.measurement_lags(steps, config.tau_s))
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
        out = autopilot.step(sensor.read(k, y) + sim.noise(), r, x_true=sim.x)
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

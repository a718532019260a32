"""PlantOptions: the simulated plant, which may differ from the controller's design model.

Used by the single-run and batch simulators, the scenarios and the plant node: the
mismatch, disturbances, output noise, turbulence, measurement delay and the actuator
between the mixer and the plant. A study run (``run`` set) draws its noise, gusts and
jitter from the study's block streams (:mod:`p15035_autopilot.model.draws`); otherwise
they come from ``seed`` alone.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np

from . import draws
from .actuators import Actuator
from .disturbances import Fault
from .disturbances import sequence as disturbance_sequence
from .plant import get_model, perturbed, PlantSimulator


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
    run : int, optional
        Run index of a study whose seed is ``seed``: noise, gusts and jitter are the run's
        columns of the study's block draws (:mod:`p15035_autopilot.model.draws`); None:
        they come from ``seed`` alone.
    disturbances : tuple of Profile
        Disturbance profiles (:mod:`p15035_autopilot.model.disturbances`), added to the
        constant, sine and turbulence on their channel.
    fault : Fault, optional
        One elevon's loss of effectiveness or stuck angle between the mixer and the
        plant (unknown to the controller).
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
    run: int | None = None
    disturbances: tuple = ()
    fault: Fault | None = None

    def __post_init__(self) -> None:
        from .turbulence import CHANNELS, INTENSITIES_KT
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

    def actuator(self, tau_s: float, runs: int | None = None) -> Actuator:
        """Return the delay, dead band and rate limit between the mixer and the plant."""
        return Actuator(self.delay_steps, self.rate_limit_deg_s, tau_s, self.dead_band_deg,
                        runs)

    def _column(self) -> tuple[int, int]:
        return divmod(int(self.run), draws.BLOCK_RUNS)

    def _gusts(self, steps: int, tau_s: float) -> tuple[np.ndarray, np.ndarray]:
        if self.run is None:
            from .turbulence import gusts
            return gusts(self.turbulence, self.seed, steps, tau_s)
        block, col = self._column()
        matched, unmatched = draws.gusts(self.turbulence, self.seed, block, steps, tau_s)
        return matched[:, col], unmatched[:, col]

    def noise_sequence(self, steps: int) -> np.ndarray | None:
        """Return the output noise on [phi, psi] at every step, (steps, 2) [deg] (None: none).

        ``default_rng(seed).normal(0, noise_deg, (steps, 2))`` (two numbers a sample, as
        :class:`~p15035_autopilot.model.plant.PlantSimulator` draws them), or for a study
        run ``noise_deg`` times its column of the block's normals.
        """
        if not self.noise_deg > 0:
            return None
        if self.run is None:
            return np.random.default_rng(self.seed).normal(0.0, self.noise_deg, (steps, 2))
        block, col = self._column()
        return self.noise_deg * draws.noise(self.seed, block, steps)[:, :, col]

    def matched_sequence(self, steps: int, tau_s: float) -> np.ndarray:
        """Return the matched disturbance on dD at every step [deg]: constant + sine + gusts."""
        k = np.arange(steps)
        d = np.full(steps, float(self.disturbance_deg))
        if self.disturbance_sine_deg:
            d = self.disturbance_deg + self.disturbance_sine_deg * np.sin(
                2 * math.pi * k * tau_s / self.disturbance_period_s)
        if self.turbulence != 'none' and self.turbulence_channel in ('matched', 'both'):
            d = d + self._gusts(steps, tau_s)[0]
        profiles = disturbance_sequence(self.disturbances, 'matched', steps, tau_s)
        return d if profiles is None else d + profiles

    def output_sequence(self, steps: int, tau_s: float) -> np.ndarray | None:
        """Return the unmatched roll-angle perturbation at every step [deg] (None: none)."""
        profiles = disturbance_sequence(self.disturbances, 'unmatched', steps, tau_s)
        if self.turbulence == 'none' or self.turbulence_channel == 'matched':
            return profiles
        out = self._gusts(steps, tau_s)[1]
        return out if profiles is None else out + profiles

    def fault_arrays(self, steps: int, tau_s: float):
        """Return the fault's per-surface (gain, offset), each (2, steps) (None: no fault)."""
        return None if self.fault is None else self.fault.surface_arrays(steps, tau_s)

    def measurement_lags(self, steps: int, tau_s: float) -> np.ndarray | None:
        """Return the age of the outputs the controller reads at every step [samples] (None: 0).

        ``(delay + jitter * default_rng((seed, 2)).uniform(-1, 1, steps)) / tau_s`` (a
        study run: its column of the block's jitter draws).
        """
        if self.measurement_delay_s == 0:
            return None
        if self.run is None:
            u = np.random.default_rng((int(self.seed), 2)).uniform(-1.0, 1.0, steps)
        else:
            block, col = self._column()
            u = draws.jitter(self.seed, block, steps)[:, col]
        return (self.measurement_delay_s + self.measurement_jitter_s * u) / tau_s

    def build(self, x0, tau_s: float) -> PlantSimulator:
        """Build the plant simulator these options describe.

        Its own noise generator (``measure()``, for a plant that runs without end, as the
        plant node) draws ``default_rng(seed)``, which is :meth:`noise_sequence` only for
        ``run`` None; ``simulate`` reads :meth:`noise_sequence` through the sensor model.
        """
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


@dataclass(frozen=True, eq=False)
class PlantDraws:
    """Study runs ``start`` .. ``start + runs - 1`` as arrays (the vectorised PlantOptions).

    Parameters
    ----------
    base : PlantOptions
        The fixed fields; ``seed`` is the study's seed, ``run`` None.
    start, runs : int
        First run and number of runs.
    values : dict
        Drawn field -> ndarray (runs,) of its values.

    The sequences below are those :class:`PlantOptions` of each run (``options(i)``) would
    give, made for all runs at once with the runs on the last axis.
    """

    base: PlantOptions
    start: int
    runs: int
    values: dict
    events: tuple | None = None
    """Per run (profiles, fault) of :func:`p15035_autopilot.model.disturbances.draw`, or
    None when the scenario has neither."""

    def __len__(self) -> int:
        return self.runs

    def value(self, name: str) -> np.ndarray:
        """Return field ``name`` of every run, (runs,)."""
        v = self.values.get(name)
        return np.full(self.runs, float(getattr(self.base, name))) if v is None else v

    def options(self, i: int) -> PlantOptions:
        """Return the PlantOptions of run ``start + i`` (to replay it with ``simulate``)."""
        if not 0 <= i < self.runs:
            raise IndexError(f'run {i} of {self.runs}')
        from dataclasses import replace
        extra = {}
        if self.events is not None:
            extra = {'disturbances': self.events[i][0], 'fault': self.events[i][1]}
        return replace(self.base, run=self.start + i,
                       **{k: float(v[i]) for k, v in self.values.items()}, **extra)

    def _gather(self, draw) -> np.ndarray:
        return draws.gather(draw, self.start, self.runs)

    def perturbed(self) -> tuple[np.ndarray, np.ndarray]:
        """Return A (runs, n, n) and b (runs, n) of :func:`..plant.perturbed`, run by run.

        Every pole z of the nominal model becomes z ** pole_scale (principal branch),
        the monic polynomial of the scaled poles its first row, b the nominal b times
        gain_scale: the per-run function's arithmetic on arrays.
        """
        nominal = get_model(self.base.model)
        if not nominal.is_shift_register():
            raise ValueError('perturbed() needs a companion-form model (b = e1, shift register)')
        gain, pole = self.value('gain_scale'), self.value('pole_scale')
        if not (np.all(gain > 0) and np.all(pole > 0)):
            raise ValueError('gain_scale and pole_scale must be > 0')
        n = nominal.n
        logp = np.log(np.linalg.eigvals(nominal.A).astype(complex))
        roots = np.exp(pole[:, None] * logp[None, :])               # (runs, n)
        poly = np.zeros((self.runs, n + 1), dtype=complex)         # np.poly, row by row
        poly[:, 0] = 1.0
        for j in range(n):
            poly[:, 1:j + 2] = poly[:, 1:j + 2] + poly[:, :j + 1] * (-roots[:, j:j + 1])
        A = np.broadcast_to(nominal.A, (self.runs, n, n)).copy()
        A[:, 0, :] = -np.real(poly[:, 1:])
        return A, nominal.b[None, :] * gain[:, None]

    def matched_sequences(self, steps: int, tau_s: float) -> np.ndarray:
        """Return the matched disturbance on dD (steps, runs) [deg]: constant + sine + gusts."""
        d0 = self.value('disturbance_deg')
        d = np.broadcast_to(d0, (steps, self.runs)).copy()
        sine = self.value('disturbance_sine_deg')
        if np.any(sine != 0):
            k = np.arange(steps)
            phase = (2 * math.pi * k * tau_s)[:, None] / self.value('disturbance_period_s')
            d = np.where(sine != 0, d0 + sine * np.sin(phase), d)
        b = self.base
        if b.turbulence != 'none' and b.turbulence_channel in ('matched', 'both'):
            d = d + self._gather(lambda blk: draws.gusts(b.turbulence, b.seed, blk, steps,
                                                         tau_s)[0])
        extra = self._profiles('matched', steps, tau_s)
        return d if extra is None else d + extra

    def _profiles(self, channel: str, steps: int, tau_s: float) -> np.ndarray | None:
        """Sum of each run's profiles on ``channel``, (steps, runs) (None: none)."""
        if self.events is None or not any(
                p.channel == channel for profiles, _ in self.events for p in profiles):
            return None
        out = np.zeros((steps, self.runs))
        for i, (profiles, _) in enumerate(self.events):
            seq = disturbance_sequence(profiles, channel, steps, tau_s)
            if seq is not None:
                out[:, i] = seq
        return out

    def fault_arrays(self, steps: int, tau_s: float):
        """Return the faults' gain and offset, each (runs, 2, steps) (None: no fault)."""
        if self.events is None or all(f is None for _, f in self.events):
            return None
        gain, offset = np.ones((self.runs, 2, steps)), np.zeros((self.runs, 2, steps))
        for i, (_, fault) in enumerate(self.events):
            if fault is not None:
                gain[i], offset[i] = fault.surface_arrays(steps, tau_s)
        return gain, offset

    def output_sequences(self, steps: int, tau_s: float) -> np.ndarray | None:
        """Return the unmatched roll-angle perturbation (steps, runs) [deg] (None: none)."""
        b = self.base
        extra = self._profiles('unmatched', steps, tau_s)
        if b.turbulence == 'none' or b.turbulence_channel == 'matched':
            return extra
        out = self._gather(lambda blk: draws.gusts(b.turbulence, b.seed, blk, steps,
                                                   tau_s)[1])
        return out if extra is None else out + extra

    def measurement_lags(self, steps: int, tau_s: float) -> np.ndarray | None:
        """Return the age of the outputs read (steps, runs) [samples] (None: none)."""
        b = self.base
        if b.measurement_delay_s == 0:
            return None
        u = self._gather(lambda blk: draws.jitter(b.seed, blk, steps))
        return (b.measurement_delay_s + b.measurement_jitter_s * u) / tau_s

    def noise_sequences(self, steps: int) -> np.ndarray | None:
        """Return the output noise (steps, 2, runs) [deg] (None: none)."""
        sigma = self.value('noise_deg')
        if not np.any(sigma > 0):
            return None
        return draws.scaled_noise(self.base.seed, self.start, self.runs, steps, sigma)

"""The actuator between the mixer and the plant: delay, dead band, rate limit (one model).

One class for a single run (floats) and for many runs at once (arrays of runs): the
simulators (:mod:`p15035_autopilot.sim.simulation`, :mod:`p15035_autopilot.sim.batch`)
and the plant nodes use it, so the servo is written once. The per-surface limit is the
mixer's clamp (:func:`p15035_autopilot.control.mixer.clamp`), applied before this.
"""

from __future__ import annotations

import math

import numpy as np


class Actuator:
    """Transport delay of ``delay_steps`` samples, a dead band, then a dD rate limit [deg/s].

    Starts at dD = 0 (a delayed command is 0 until the first one arrives). Dead band: a
    command within ``dead_band_deg`` of the current position leaves the surfaces where
    they are; otherwise they move towards it (rate limited).

    Parameters
    ----------
    delay_steps : int
        Samples of transport delay (>= 0).
    rate_limit_deg_s : float
        dD rate limit [deg/s] (> 0; inf: none).
    tau_s : float
        Sample period [s].
    dead_band_deg : float
        Dead band on dD [deg] (>= 0).
    runs : int, optional
        None: one run, :meth:`apply` takes and returns floats; else arrays (runs,).
    """

    def __init__(self, delay_steps: int = 0, rate_limit_deg_s: float = math.inf,
                 tau_s: float = 0.2, dead_band_deg: float = 0.0, runs: int | None = None):
        if int(delay_steps) != delay_steps or delay_steps < 0:
            raise ValueError(f'delay_steps >= 0 (integer) failed (delay_steps = {delay_steps})')
        if not rate_limit_deg_s > 0:
            raise ValueError(f'rate_limit_deg_s > 0 failed (rate_limit_deg_s = '
                             f'{rate_limit_deg_s})')
        if not dead_band_deg >= 0:
            raise ValueError(f'dead_band_deg >= 0 failed (dead_band_deg = {dead_band_deg})')
        self.delay_steps = int(delay_steps)
        self.max_step_deg = rate_limit_deg_s * tau_s
        self.dead_band_deg = float(dead_band_deg)
        self.runs = runs
        zero = (lambda: 0.0) if runs is None else (lambda: np.zeros(runs))
        self.queue = [zero() for _ in range(self.delay_steps)]
        self.output_deg = zero()

    @property
    def active(self) -> bool:
        """Return False when :meth:`apply` returns its input unchanged."""
        return bool(self.delay_steps or math.isfinite(self.max_step_deg) or self.dead_band_deg)

    def apply(self, dD_deg):
        """Return the dD reaching the plant this sample for the mixer output dD_deg."""
        if self.runs is not None:
            return self._apply_runs(dD_deg)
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

    def _apply_runs(self, u: np.ndarray) -> np.ndarray:
        """:meth:`apply` on every run: the same comparisons, elementwise."""
        if self.delay_steps:
            self.queue.append(np.array(u))
            u = self.queue.pop(0)
        act = self.output_deg
        if self.dead_band_deg > 0:
            u = np.where(np.abs(u - act) <= self.dead_band_deg, act, u)
        if math.isfinite(self.max_step_deg):
            m = self.max_step_deg
            u = act + np.minimum(np.maximum(u - act, -m), m)
        self.output_deg = u
        return u


class ActuatedPlant:
    """A plant (``measure()``, ``advance(dD)``) behind an :class:`Actuator`.

    ``advance`` passes the mixer's dD through the actuator first; everything else is the
    plant's (the plant node flies its PlantOptions this way, as the simulators do).
    """

    def __init__(self, plant, actuator: Actuator):
        self.plant = plant
        self.actuator = actuator

    def measure(self):
        return self.plant.measure()

    def advance(self, dD_deg: float) -> None:
        self.plant.advance(self.actuator.apply(dD_deg))

    def __getattr__(self, name: str):
        return getattr(self.__dict__['plant'], name)

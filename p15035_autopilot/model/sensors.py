"""What the controller reads of the outputs: measurement delay, jitter and noise (one model).

The outputs are read ``lag`` samples old (linear interpolation between samples, the first
sample held before the start), plus this sample's output noise. :class:`Sensor` is one run
(floats), :class:`SensorBatch` the same arithmetic on every run of a batch at once; the
lags and noise sequences come from :class:`~p15035_autopilot.model.plant_options.PlantOptions`.
"""

from __future__ import annotations

import math

import numpy as np


class Sensor:
    """One run: ``read(k, y)`` takes the true output y(k) and returns what is measured.

    Parameters
    ----------
    lags : ndarray, shape (steps,), optional
        Age of the outputs read at each step [samples]; None for the current sample.
    noise : ndarray, shape (steps, 2), optional
        Output noise added to [phi, psi] [deg]; None for none.
    """

    def __init__(self, lags: np.ndarray | None, noise: np.ndarray | None = None):
        self.lags = lags
        self.noise = noise
        self.history: list[np.ndarray] = []

    def read(self, k: int, y: np.ndarray) -> np.ndarray:
        if self.lags is not None:
            self.history.append(y)
            lag = self.lags[k]
            i = int(math.floor(lag))
            a = lag - i
            newer = self.history[max(k - i, 0)]
            older = self.history[max(k - i - 1, 0)]
            y = (1.0 - a) * newer + a * older
        return y if self.noise is None else y + self.noise[k]


class SensorBatch:
    """Every run: true outputs y = C x (+ the unmatched roll perturbation) and the reading.

    ``measure(k, x, y_true, y_meas)`` fills y_true (2, R) and y_meas (2, R).

    Parameters
    ----------
    C : ndarray, shape (2, n)
        Output matrix.
    steps : int
        Samples of the run.
    output_disturbance : ndarray, shape (steps, R), optional
        Added to the true roll [deg].
    noise : ndarray, shape (steps, 2, R), optional
        Output noise [deg].
    lags : ndarray, shape (steps, R), optional
        Age of the outputs read [samples].
    """

    def __init__(self, C, steps: int, output_disturbance=None, noise=None, lags=None):
        self.C = C
        self.out = None if output_disturbance is None else np.ascontiguousarray(
            output_disturbance[:steps])
        self.noise = None if noise is None else np.ascontiguousarray(noise[:steps])
        self.lags = None
        if lags is not None:
            lags = lags[:steps]
            R = lags.shape[1]
            whole = np.floor(lags)
            self.frac = np.ascontiguousarray(lags - whole)
            k = np.arange(steps)[:, None]
            self.newer = np.maximum(k - whole, 0).astype(np.intp)
            self.older = np.maximum(k - whole - 1, 0).astype(np.intp)
            self.history = np.empty((steps, 2, R))
            self.cols = np.arange(R)
            self.lags = lags

    def measure(self, k: int, x, y_true, y_meas) -> None:
        np.matmul(self.C, x, out=y_true)
        if self.out is not None:
            y_true[0] += self.out[k]
        if self.lags is None:
            y_meas[:] = y_true
        else:
            h = self.history
            h[k] = y_true
            a = self.frac[k]
            newer = h[self.newer[k], :, self.cols].T
            older = h[self.older[k], :, self.cols].T
            np.multiply(newer, 1.0 - a, out=y_meas)
            y_meas += a * older
        if self.noise is not None:
            y_meas += self.noise[k]

"""State estimation from measured roll and yaw.

The four model states are not physical, so every state-based law runs on an
estimate. Each estimator has the same two calls per sample: ``update(y)`` with the
measured [phi, psi] [deg] at step k returns x_hat(k); ``predict(u)`` takes the
*applied* (post-limit) dD [deg] of step k.
"""

from __future__ import annotations

from collections import deque

import numpy as np
import scipy.linalg

from .plant import LateralModel


class TrueState:
    """Full-state mode: the law reads the plant state itself (simulation only)."""

    name = 'true'
    disturbance_estimate = 0.0

    def reset(self) -> None:
        """Nothing to forget."""

    def update(self, y: np.ndarray, *, x_true: np.ndarray | None = None) -> np.ndarray:
        if x_true is None:
            raise ValueError('the "true" estimator needs the plant state (simulation only)')
        return np.array(x_true, dtype=float)

    def predict(self, u_applied: float) -> None:
        """Nothing to propagate."""


class SteadyStateKalman:
    """Steady-state Kalman filter (current-estimate form), offset-free.

    The model is augmented with a constant matched input disturbance d,
    x(k+1) = A x + b (u + d), d(k+1) = d, so that a constant disturbance on dD biases
    neither the state estimate nor, through it, the laws. The gain comes from
    scipy.linalg.solve_discrete_are.

    Parameters
    ----------
    model : LateralModel
        Design model.
    process_var_deg2 : float
        Variance of white noise entering with dD [deg^2].
    measurement_var_deg2 : float
        Variance of the noise on each of phi and psi [deg^2].
    disturbance_var_deg2 : float
        Random-walk variance of the disturbance state per sample [deg^2];
        0 removes the disturbance state.
    """

    name = 'kalman'

    def __init__(self, model: LateralModel, *, process_var_deg2: float = 1e-2,
                 measurement_var_deg2: float = 4e-2, disturbance_var_deg2: float = 1e-3):
        for label, v in (('process_var_deg2', process_var_deg2),
                         ('measurement_var_deg2', measurement_var_deg2)):
            if not (np.isfinite(v) and v > 0):
                raise ValueError(f'{label} > 0 failed ({label} = {v})')
        if not (np.isfinite(disturbance_var_deg2) and disturbance_var_deg2 >= 0):
            raise ValueError(f'disturbance_var_deg2 >= 0 failed ({disturbance_var_deg2})')
        n = model.n
        self.n = n
        self.augmented = disturbance_var_deg2 > 0
        if self.augmented:
            A = np.block([[model.A, model.b[:, None]], [np.zeros((1, n)), np.ones((1, 1))]])
            b = np.concatenate([model.b, [0.0]])
            C = np.hstack([model.C, np.zeros((2, 1))])
            Q = np.zeros((n + 1, n + 1))
            Q[:n, :n] = process_var_deg2 * np.outer(model.b, model.b)
            Q[n, n] = disturbance_var_deg2
        else:
            A, b, C = model.A, model.b, model.C
            Q = process_var_deg2 * np.outer(model.b, model.b)
        R = measurement_var_deg2 * np.eye(2)
        P = scipy.linalg.solve_discrete_are(A.T, C.T, Q, R)
        self.gain = P @ C.T @ np.linalg.inv(C @ P @ C.T + R)
        self.covariance = P
        self._A, self._b, self._C = A, b, C
        self.reset()

    def reset(self) -> None:
        """Prior x_hat(0|-1) = 0."""
        self._prior = np.zeros(self._A.shape[0])
        self._post = self._prior.copy()

    @property
    def disturbance_estimate(self) -> float:
        """Estimated matched disturbance on dD [deg] (0 without the disturbance state)."""
        return float(self._post[self.n]) if self.augmented else 0.0

    def update(self, y: np.ndarray, *, x_true: np.ndarray | None = None) -> np.ndarray:
        innovation = np.asarray(y, dtype=float) - self._C @ self._prior
        self._post = self._prior + self.gain @ innovation
        return self._post[:self.n].copy()

    def predict(self, u_applied: float) -> None:
        self._prior = self._A @ self._post + self._b * u_applied

    def error_poles(self) -> np.ndarray:
        """Eigenvalues of the estimation-error dynamics (I - L C) A."""
        return np.linalg.eigvals((np.eye(self._A.shape[0]) - self.gain @ self._C) @ self._A)


class TwoSampleReconstructor:
    """Exact reconstruction from y(k) and y(k-2) for the shift-register model.

    With x(k) = [v(k), v(k-1), v(k-2), v(k-3)] and C = [C2, 0], C2 invertible:
    [v(k), v(k-1)] = C2^-1 y(k) and [v(k-2), v(k-3)] = C2^-1 y(k-2). No model of the
    input is needed, and the estimate is exact after two samples, but the noise
    gain is ||C2^-1|| (about 70 deg of state per deg of output on the printed model).
    """

    name = 'reconstruct'
    disturbance_estimate = 0.0

    def __init__(self, model: LateralModel):
        if model.n != 4 or not model.is_shift_register() or np.any(model.C[:, 2:]):
            raise ValueError('two-sample reconstruction needs the 4-state shift-register '
                             'model with C = [C2, 0]')
        C2 = model.C[:, :2]
        if abs(np.linalg.det(C2)) < 1e-12:
            raise ValueError('C[:, :2] is singular: reconstruction impossible')
        self._inv = np.linalg.inv(C2)
        self.noise_gain = float(np.linalg.norm(self._inv, 2))
        self.reset()

    def reset(self) -> None:
        """Forget the past outputs (missing ones count as zero)."""
        self._history: deque[np.ndarray] = deque([np.zeros(2)] * 2, maxlen=2)

    def update(self, y: np.ndarray, *, x_true: np.ndarray | None = None) -> np.ndarray:
        y = np.asarray(y, dtype=float)
        older = self._history[0]          # y(k-2)
        self._history.append(y)
        return np.concatenate([self._inv @ y, self._inv @ older])

    def predict(self, u_applied: float) -> None:
        """The reconstruction needs no input."""


ESTIMATORS = ('true', 'kalman', 'reconstruct')


def make_estimator(name: str, model: LateralModel, **kalman_options):
    """Estimator by name: ``true``, ``kalman`` or ``reconstruct``."""
    if name == 'true':
        return TrueState()
    if name == 'kalman':
        return SteadyStateKalman(model, **kalman_options)
    if name == 'reconstruct':
        return TwoSampleReconstructor(model)
    raise ValueError(f'unknown estimator {name!r}; choose one of {list(ESTIMATORS)}')

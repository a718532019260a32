"""State estimation from measured roll and yaw.

The four model states are not physical, so every state-based law runs on an
estimate. Each estimator has the same two calls per sample: ``update(y)`` with the
measured [phi, psi] [deg] at step k returns x_hat(k); ``predict(u)`` takes the
*applied* (post-limit) dD [deg] of step k.

``update`` returns an ndarray; ``update_floats`` is the same update returning a tuple of
floats, the form :class:`~p15035_autopilot.autopilot.LateralAutopilot` runs every sample
(numpy calls on 4-vectors cost more than the arithmetic, so the hot path uses none).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from .plant import LateralModel


def _floats(v) -> tuple:
    """Convert a 1-D array or sequence to a tuple of floats."""
    return tuple(v.tolist()) if isinstance(v, np.ndarray) else tuple(map(float, v))


class TrueState:
    """Full-state mode: the law reads the plant state itself (simulation only)."""

    name = 'true'
    disturbance_estimate = 0.0

    def reset(self) -> None:
        """Nothing to forget."""

    def update(self, y: np.ndarray, *, x_true: np.ndarray | None = None) -> np.ndarray:
        return np.array(self.update_floats(y, x_true=x_true))

    def update_floats(self, y, *, x_true=None) -> tuple:
        """x_true as a tuple of floats."""
        if x_true is None:
            raise ValueError('the "true" estimator needs the plant state (simulation only)')
        return _floats(x_true)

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

    Notes
    -----
    Per sample, with L the steady gain (``gain``):

        update   x_hat(k|k)   = x_hat(k|k-1) + L (y(k) - C x_hat(k|k-1))
        predict  x_hat(k+1|k) = A x_hat(k|k) + b u(k)

    Both are fixed linear maps, so they are run fused in plain floats:
    x_hat(k|k) = F x_hat(k-1|k-1) + g u(k-1) + L y(k), F = (I - L C) A, g = (I - L C) b;
    ``predict`` only records u(k). The filter is written for the 4-state model (5), with
    the disturbance state or without it (then padded with a zero state).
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
        if n != 4:
            raise ValueError(f'the Kalman filter is written for the 4-state model, got n = {n}')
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
        m = A.shape[0]
        IKC = np.eye(m) - self.gain @ C
        rows = np.zeros((5, 8))                   # [F | g | L], padded to 5 states
        rows[:m, :m] = IKC @ A
        rows[:m, 5] = IKC @ b
        rows[:m, 6:] = self.gain
        self._rows = tuple(tuple(r) for r in rows.tolist())
        self.reset()

    def reset(self) -> None:
        """Prior x_hat(0|-1) = 0."""
        self._post = [0.0] * 5               # x_hat(k|k), disturbance last
        self._last = ((0.0,) * 5, 0.0)       # (x_hat(k-1|k-1), u(k-1)), giving the prior

    @property
    def disturbance_estimate(self) -> float:
        """Estimated matched disturbance on dD [deg] (0 without the disturbance state)."""
        return float(self._post[4]) if self.augmented else 0.0

    def update(self, y: np.ndarray, *, x_true: np.ndarray | None = None) -> np.ndarray:
        return np.array(self.update_floats(y))

    def update_floats(self, y, *, x_true=None) -> list:
        """x_hat(k|k) (first n states) as floats from the measured [phi, psi] [deg]."""
        y0, y1 = y.tolist() if isinstance(y, np.ndarray) else map(float, y)
        (p0, p1, p2, p3, p4), u = self._last
        # Rows of [F | g | L] written out (a comprehension costs half as much again).
        ((a0, a1, a2, a3, a4, a5, a6, a7), (b0, b1, b2, b3, b4, b5, b6, b7),
         (c0, c1, c2, c3, c4, c5, c6, c7), (d0, d1, d2, d3, d4, d5, d6, d7),
         (e0, e1, e2, e3, e4, e5, e6, e7)) = self._rows
        self._post = post = [
            a0 * p0 + a1 * p1 + a2 * p2 + a3 * p3 + a4 * p4 + a5 * u + a6 * y0 + a7 * y1,
            b0 * p0 + b1 * p1 + b2 * p2 + b3 * p3 + b4 * p4 + b5 * u + b6 * y0 + b7 * y1,
            c0 * p0 + c1 * p1 + c2 * p2 + c3 * p3 + c4 * p4 + c5 * u + c6 * y0 + c7 * y1,
            d0 * p0 + d1 * p1 + d2 * p2 + d3 * p3 + d4 * p4 + d5 * u + d6 * y0 + d7 * y1,
            e0 * p0 + e1 * p1 + e2 * p2 + e3 * p3 + e4 * p4 + e5 * u + e6 * y0 + e7 * y1]
        return post[:4]

    def predict(self, u_applied: float) -> None:
        self._last = (self._post, u_applied)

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
        self._inv_rows = tuple(tuple(r) for r in self._inv.tolist())
        self.noise_gain = float(np.linalg.norm(self._inv, 2))
        self.reset()

    def reset(self) -> None:
        """Forget the past outputs (missing ones count as zero)."""
        self._v_old = (0.0, 0.0)       # C2^-1 y(k-1) = [v(k-1), v(k-2)]
        self._v_older = (0.0, 0.0)     # C2^-1 y(k-2) = [v(k-2), v(k-3)]

    def update(self, y: np.ndarray, *, x_true: np.ndarray | None = None) -> np.ndarray:
        return np.array(self.update_floats(y))

    def update_floats(self, y, *, x_true=None) -> tuple:
        """[C2^-1 y(k), C2^-1 y(k-2)] as a tuple of floats."""
        y0, y1 = y.tolist() if isinstance(y, np.ndarray) else map(float, y)
        (a, b), (c, d) = self._inv_rows
        v = (a * y0 + b * y1, c * y0 + d * y1)
        x = v + self._v_older
        self._v_older, self._v_old = self._v_old, v
        return x

    def predict(self, u_applied: float) -> None:
        """Do nothing: the reconstruction needs no input."""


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

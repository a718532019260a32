"""Steady-state Kalman gain of the disturbance-augmented roll/yaw model.

One design, used by the estimator (:class:`~p15035_autopilot.control.estimators.SteadyStateKalman`)
and by the laws that schedule a table of such gains (:mod:`~p15035_autopilot.laws.dsmc_akf`).
The model is augmented with the matched input disturbance d, x(k+1) = A x + b (u + d),
as a random walk d(k+1) = d(k) + w_d (variance ``disturbance_var_deg2``), or, with a
rate variance > 0, as an integrated random walk d(k+1) = d(k) + g(k), g(k+1) = g(k) + w_g;
a disturbance variance of 0 leaves the model as it is. Current-estimate form: with the
prior x(k|k-1) = A x(k-1|k-1) + b u(k-1), the update is x(k|k) = prior + L (y - C prior).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, eq=False)
class KalmanDesign:
    """Augmented model, steady-state gain and prior covariance (all in degrees).

    Attributes
    ----------
    A, b, C : ndarray
        Augmented model (size n + k, k = 0, 1 or 2 disturbance states).
    gain : ndarray, shape (n + k, 2)
        Steady-state gain L of the current-estimate update.
    covariance : ndarray
        Prior (one-step prediction) error covariance P, the DARE solution.
    innovation_covariance : ndarray, shape (2, 2)
        C P C^T + R, the covariance of the innovation y - C prior when the model holds.
    """

    A: np.ndarray
    b: np.ndarray
    C: np.ndarray
    gain: np.ndarray
    covariance: np.ndarray
    innovation_covariance: np.ndarray

    @property
    def size(self) -> int:
        """State size n + k."""
        return self.A.shape[0]


def kalman_design(model, process_var_deg2: float, measurement_var_deg2: float,
                  disturbance_var_deg2: float, rate_var_deg2: float = 0.0) -> KalmanDesign:
    """Design the filter of the module docstring on ``model`` (a LateralModel).

    Parameters
    ----------
    model : LateralModel
        Design model (A, b, C).
    process_var_deg2 : float
        Variance of white noise entering with dD [deg^2].
    measurement_var_deg2 : float
        Variance of the noise on each of phi and psi [deg^2].
    disturbance_var_deg2 : float
        Random-walk variance of d per sample [deg^2] (0: no disturbance state).
    rate_var_deg2 : float
        Random-walk variance of the change of d per sample [deg^2] (0: d alone).
    """
    n = model.n
    if disturbance_var_deg2 > 0:
        k = 2 if rate_var_deg2 > 0 else 1            # d, or d and its change g
        D = np.eye(k) + np.eye(k, k=1)               # d+ = d (+ g), g+ = g
        A = np.block([[model.A, np.outer(model.b, np.eye(k)[0])],
                      [np.zeros((k, n)), D]])
        b = np.concatenate([model.b, np.zeros(k)])
        C = np.hstack([model.C, np.zeros((2, k))])
        Q = np.zeros((n + k, n + k))
        Q[:n, :n] = process_var_deg2 * np.outer(model.b, model.b)
        Q[n, n] = disturbance_var_deg2
        if k == 2:
            Q[n + 1, n + 1] = rate_var_deg2
    else:
        A, b, C = model.A, model.b, model.C
        Q = process_var_deg2 * np.outer(model.b, model.b)
    R = measurement_var_deg2 * np.eye(2)
    from scipy.linalg import solve_discrete_are   # 0.2 s to import: only when designed
    P = solve_discrete_are(A.T, C.T, Q, R)
    S = C @ P @ C.T + R
    return KalmanDesign(A, b, C, P @ C.T @ np.linalg.inv(S), P, S)

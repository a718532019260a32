"""State estimation from measured roll and yaw.

The four model states are not physical, so every state-based law runs on an estimate.
Each estimator is linear in its own state e, the applied dD of the previous sample and the
measured [phi, psi] [deg] (see :class:`~p15035_autopilot.laws.law.AffineEstimator`): it is
written here as the textbook formulas read, and the controller step and the batch
simulator run the rows derived from them.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..laws.kalman_gain import kalman_design
from ..laws.law import AffineEstimator
from ..model.declare import Declared, param
from ..model.plant import LateralModel


@dataclass(frozen=True)
class KalmanParams(Declared):
    """Noise variances of the steady-state Kalman filter (:class:`SteadyStateKalman`)."""

    process_var_deg2: float = param(1e-2, unit='deg^2', low=0.0, low_open=True,
                                    tune=(1e-4, 1.0), tune_log=True,
                                    why='variance of white noise entering with dD')
    measurement_var_deg2: float = param(4e-2, unit='deg^2', low=0.0, low_open=True,
                                        why='variance of the noise on each of phi and psi')
    disturbance_var_deg2: float = param(1e-3, unit='deg^2', low=0.0, tune=(1e-4, 1.0),
                                        tune_log=True,
                                        why='random-walk variance of the matched '
                                            'disturbance per sample (0: no disturbance '
                                            'state)')
    disturbance_rate_var_deg2: float = param(0.0, unit='deg^2', low=0.0, tune=(1e-8, 1e-2),
                                             tune_log=True,
                                             why='random-walk variance of the matched '
                                                 'disturbance change per sample (0: a '
                                                 'constant-disturbance model, > 0: d and d-dot)')


class TrueState(AffineEstimator):
    """Full-state mode: the law reads the plant state itself (simulation only)."""

    name = 'true'
    uses_true_state = True

    def __init__(self, model: LateralModel):
        self.n = self.size = model.n

    def linear(self, e, u, y, x_true):
        """e(k) = x(k)."""
        return x_true

    def output(self, e):
        """x_hat = e."""
        return e


class SteadyStateKalman(AffineEstimator):
    """Steady-state Kalman filter (current-estimate form), offset-free.

    The model is augmented with a constant matched input disturbance d,
    x(k+1) = A x + b (u + d), d(k+1) = d, so that a constant disturbance on dD biases
    neither the state estimate nor, through it, the laws. With a rate variance > 0 the
    disturbance model is second order (an integrated random walk, the constant-velocity
    model of tracking filters): d(k+1) = d(k) + g(k), g(k+1) = g(k) + w_g, so that a ramp
    is estimated without lag and a slow sine with less (the estimate of d(k) is a
    one-sample prediction from y(k), which sees d only up to k - 1). The gain comes from
    :func:`~p15035_autopilot.laws.kalman_gain.kalman_design` (scipy's DARE).

    Parameters
    ----------
    model : LateralModel
        Design model.
    variances : KalmanParams
        Process, measurement and disturbance variances [deg^2] (a disturbance variance
        of 0 removes the disturbance state).
    """

    name = 'kalman'

    def __init__(self, model: LateralModel, variances: KalmanParams = KalmanParams()):
        variances = KalmanParams(**variances.values())       # checks a replaced one too
        process_var_deg2 = variances.process_var_deg2
        measurement_var_deg2 = variances.measurement_var_deg2
        disturbance_var_deg2 = variances.disturbance_var_deg2
        rate_var_deg2 = variances.disturbance_rate_var_deg2
        self.variances = variances
        self.n = model.n
        self.augmented = disturbance_var_deg2 > 0
        design = kalman_design(model, process_var_deg2, measurement_var_deg2,
                               disturbance_var_deg2, rate_var_deg2)
        self.design = design
        self.gain = design.gain
        self.covariance = design.covariance
        self.A, self.b, self.C = design.A, design.b, design.C
        self.size = design.size
        self.rows    # derive now

    def linear(self, e, u, y, x_true):
        """Predict x_hat(k|k-1) = A x_hat(k-1|k-1) + b u(k-1), then update with y(k)."""
        prior = self.A @ e + self.b * u
        return prior + self.gain @ (y - self.C @ prior)

    def output(self, e):
        """Return the model states of x_hat(k|k)."""
        return e[:self.n]

    def disturbance(self, e):
        """Estimated matched disturbance on dD [deg] (0 without the disturbance state)."""
        return e[self.n] if self.augmented else 0.0

    def error_poles(self) -> np.ndarray:
        """Eigenvalues of the estimation-error dynamics (I - L C) A."""
        return np.linalg.eigvals((np.eye(self.size) - self.gain @ self.C) @ self.A)


class TwoSampleReconstructor(AffineEstimator):
    """Exact reconstruction from y(k) and y(k-2) for the shift-register model.

    With x(k) = [v(k), v(k-1), v(k-2), v(k-3)] and C = [C2, 0], C2 invertible:
    [v(k), v(k-1)] = C2^-1 y(k) and [v(k-2), v(k-3)] = C2^-1 y(k-2). No model of the
    input is needed, and the estimate is exact after two samples, but the noise
    gain is ||C2^-1|| (about 70 deg of state per deg of output on the printed model).
    The estimator state holds C2^-1 y of the last three samples, newest first
    (missing ones count as zero).
    """

    name = 'reconstruct'

    def __init__(self, model: LateralModel):
        if model.n != 4 or not model.is_shift_register() or np.any(model.C[:, 2:]):
            raise ValueError('two-sample reconstruction needs the 4-state shift-register '
                             'model with C = [C2, 0]')
        C2 = model.C[:, :2]
        if abs(np.linalg.det(C2)) < 1e-12:
            raise ValueError('C[:, :2] is singular: reconstruction impossible')
        self.inverse = np.linalg.inv(C2)
        self.n, self.size = 4, 6
        self.rows    # derive now

    @cached_property
    def noise_gain(self) -> float:
        """||C2^-1||_2: state error per unit of output noise."""
        return float(np.linalg.norm(self.inverse, 2))

    def linear(self, e, u, y, x_true):
        """[C2^-1 y(k), C2^-1 y(k-1), C2^-1 y(k-2)]."""
        return np.concatenate([self.inverse @ y, e[0:2], e[2:4]])

    def output(self, e):
        """[C2^-1 y(k), C2^-1 y(k-2)]."""
        return np.concatenate([e[0:2], e[4:6]])


ESTIMATORS = ('true', 'kalman', 'reconstruct')


def make_estimator(name: str, model: LateralModel,
                   variances: KalmanParams = KalmanParams()) -> AffineEstimator:
    """Estimator by name: ``true``, ``kalman`` or ``reconstruct``."""
    if name == 'true':
        return TrueState(model)
    if name == 'kalman':
        return SteadyStateKalman(model, variances)
    if name == 'reconstruct':
        return TwoSampleReconstructor(model)
    raise ValueError(f'unknown estimator {name!r}; choose one of {list(ESTIMATORS)}')

"""Discrete LQR with integral action on the roll error.

Augmented model (design model A, b, C; roll row C_phi; tau the sample period):

    x(k+1)  = A x(k) + b u(k)
    xi(k+1) = xi(k) + tau (phi(k) - r),        phi(k) = C_phi x(k)

Control u = u_ss(r) - K_x (x_hat - x_ss(r)) - k_i xi, with [K_x, k_i] the discrete LQ
gain of (A_aug, b_aug) for the cost sum(q_roll phi_e^2 + q_int xi^2 + q_state |x_e|^2
+ r_u u_e^2) (scipy.linalg.solve_discrete_are). x_ss(r), u_ss(r) is the equilibrium with
roll r, as for the DSMC. The integrator is not advanced in the direction of a saturation
(the applied dD differed from the demanded one), so it does not wind up on the limits.

The model states are not physical (a shift register of v, about 10000 v per deg of dD
at steady state), so the state weight is put on the roll output, C_phi^T C_phi, plus a
tiny q_state I for a well-posed Riccati equation.

Tuning (procedure run by ``tools/tune_baselines.py``, nominal printed model, Kalman
estimator, 10 deg roll step, 300 samples): r_u = 1 fixed; grid over q_roll (0.1..10),
q_int (1e-3..0.1) and q_state (1e-9..1e-2) minimising ITAE subject to the same
constraints as the PID: overshoot <= 10 %, max |dD| <= 10 deg, 6 dB gain margin (elevon
effectiveness doubled: still settles, overshoot <= 35 %) and steady error <= 0.02 deg
under a 0.5 deg matched disturbance. Result (the defaults below): q_roll 1, q_int 0.03,
q_state 1e-6: nominal settling (2 %) 11.8 s, overshoot 9.0 %, rise 0.95 s, max |dD|
9.75 deg, ITAE 51 deg s^2 (the slow plant pole 0.998 leaves a long tail that the
integral weight trades against overshoot); gain x2: 9.2 s, 33.4 %; gain x0.5: 13.6 s,
19.7 %.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import ClassVar

import numpy as np

from .law import AffineLaw
from ..model.declare import Declared, param


@dataclass(frozen=True)
class LQRParams(Declared):
    """LQ weights of the integral LQR; defaults: the tuning procedure above."""

    lqr_q_roll: float = param(1.0, low=0.0, low_open=True, tune=(1e-2, 1e2), tune_log=True,
                              why='weight on the roll error [1/deg^2]')
    lqr_q_int: float = param(0.03, low=0.0, low_open=True, tune=(1e-4, 1.0), tune_log=True,
                             why='weight on the integral of the roll error [1/(deg s)^2]')
    lqr_q_state: float = param(0.000001, low=0.0, tune=(1e-9, 1e-2), tune_log=True,
                               why='weight on every model state (a well-posed Riccati '
                                   'equation)')
    lqr_r_input: float = param(1.0, low=0.0, low_open=True, why='weight on dD [1/deg^2]')


def lqr_gain(A: np.ndarray, b: np.ndarray, C: np.ndarray, tau_s: float,
             weights: LQRParams = LQRParams()) -> np.ndarray:
    """LQ gain [K_x, k_i] (n + 1,) of the integral-augmented model."""
    q_roll, q_int = weights.lqr_q_roll, weights.lqr_q_int
    q_state, r_input = weights.lqr_q_state, weights.lqr_r_input
    A = np.asarray(A, dtype=float)
    n = A.shape[0]
    c_phi = np.asarray(C, dtype=float)[0]
    Aa = np.zeros((n + 1, n + 1))
    Aa[:n, :n] = A
    Aa[n, :n] = tau_s * c_phi
    Aa[n, n] = 1.0
    Ba = np.concatenate([np.asarray(b, dtype=float), [0.0]])[:, None]
    Q = np.zeros((n + 1, n + 1))
    Q[:n, :n] = q_roll * np.outer(c_phi, c_phi) + q_state * np.eye(n)
    Q[n, n] = q_int
    R = np.array([[r_input]])
    from scipy.linalg import solve_discrete_are   # 0.2 s to import: only when designed
    P = solve_discrete_are(Aa, Ba, Q, R)
    K = np.linalg.solve(R + Ba.T @ P @ Ba, Ba.T @ P @ Aa).reshape(-1)
    return K


@dataclass(frozen=True, eq=False)
class LQRIntegral(AffineLaw):
    """LQR state feedback plus integral of the roll error.

    Parameters
    ----------
    A, b, C : ndarray
        Design model.
    tau_s : float
        Sample period [s].
    weights : LQRParams
        LQ weights on roll error, its integral, every model state and dD.
    """

    name: ClassVar[str] = 'lqr'
    Params: ClassVar[type] = LQRParams
    sliding: ClassVar[bool] = False
    outputs: ClassVar[tuple] = (('u', None),)
    memory: ClassVar[tuple] = (('xi', None),)

    A: np.ndarray
    b: np.ndarray
    C: np.ndarray
    tau_s: float
    weights: LQRParams = LQRParams()

    @classmethod
    def from_config(cls, config, model) -> 'LQRIntegral':
        """Build from an AutopilotConfig (tau_s and ``gains``, a :class:`LQRParams`)."""
        return cls(model.A, model.b, model.C, config.tau_s, config.gains)

    def __post_init__(self) -> None:
        self.rows      # derive now (solves the DARE): a design that cannot be built fails here

    @cached_property
    def gain(self) -> np.ndarray:
        """[K_x, k_i] of the integral-augmented model."""
        return lqr_gain(self.A, self.b, self.C, self.tau_s, self.weights)

    @property
    def K_x(self) -> np.ndarray:
        """State gain."""
        return self.gain[:-1]

    @cached_property
    def k_i(self) -> float:
        """Integral gain."""
        return float(self.gain[-1])

    def closed_loop_poles(self) -> np.ndarray:
        """Eigenvalues of the full-state augmented closed loop."""
        A = np.asarray(self.A, dtype=float)
        n = A.shape[0]
        Aa = np.zeros((n + 1, n + 1))
        Aa[:n, :n] = A
        Aa[n, :n] = self.tau_s * np.asarray(self.C, dtype=float)[0]
        Aa[n, n] = 1.0
        Ba = np.concatenate([self.b, [0.0]])
        return np.linalg.eigvals(Aa - np.outer(Ba, self.gain))

    def linear(self, x, memory, r):
        """Roll error, reference outputs and u = u_ss - K_x (x - x_ss) - k_i xi."""
        c_phi = self.C[0]
        g = np.linalg.solve(np.eye(self.n) - self.A, self.b)
        u_ss = r / float(c_phi @ g)
        x_ss = g * u_ss
        phi_ref, psi_ref = self.C @ x_ss
        u = u_ss - self.K_x @ (x - x_ss) - self.k_i * memory[self.memory_names.index('xi')]
        return c_phi @ x - r, phi_ref, psi_ref, u

    def control(self, lin, memory, r, ops):
        """Return the control row (the control is linear)."""
        return lin.u, None

    def advance(self, lin, memory, pending, demanded, applied, ops):
        """Advance the integral unless that pushes u further into the limit."""
        diff = demanded - applied                    # nonzero: the limit cut the command
        d_xi = self.tau_s * lin.sigma
        # u changes by -k_i d_xi: skip when that moves u further past the limit.
        into_limit = (ops.abs(diff) > 1e-12) & (diff * (-self.k_i * d_xi) > 0)
        xi = memory.xi
        return (ops.where(into_limit, xi, xi + d_xi),)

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

Tuning (procedure run by ``bench/tune_baselines.py``, nominal printed model, Kalman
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

from dataclasses import dataclass, field
import math

import numpy as np
import scipy.linalg

# Result of the tuning procedure above (see bench/tune_baselines.py).
LQR_Q_ROLL = 1.0
LQR_Q_INTEGRAL = 0.03
LQR_Q_STATE = 1e-6
LQR_R_INPUT = 1.0


def lqr_gain(A: np.ndarray, b: np.ndarray, C: np.ndarray, tau_s: float, *,
             q_roll: float = LQR_Q_ROLL, q_int: float = LQR_Q_INTEGRAL,
             q_state: float = LQR_Q_STATE, r_input: float = LQR_R_INPUT) -> np.ndarray:
    """LQ gain [K_x, k_i] (n + 1,) of the integral-augmented model."""
    for name, v in (('q_roll', q_roll), ('q_int', q_int), ('r_input', r_input)):
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f'lqr {name} > 0 failed ({name} = {v})')
    if not (math.isfinite(q_state) and q_state >= 0):
        raise ValueError(f'lqr q_state >= 0 failed (q_state = {q_state})')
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
    P = scipy.linalg.solve_discrete_are(Aa, Ba, Q, R)
    K = np.linalg.solve(R + Ba.T @ P @ Ba, Ba.T @ P @ Aa).reshape(-1)
    return K


@dataclass
class LQRIntegral:
    """LQR state feedback plus integral of the roll error.

    Parameters
    ----------
    A, b, C : ndarray
        Design model.
    tau_s : float
        Sample period [s].
    q_roll, q_int, q_state, r_input : float
        LQ weights on roll error [1/deg^2], its integral [1/(deg s)^2], every model state,
        and dD [1/deg^2].
    """

    A: np.ndarray
    b: np.ndarray
    C: np.ndarray
    tau_s: float
    q_roll: float = LQR_Q_ROLL
    q_int: float = LQR_Q_INTEGRAL
    q_state: float = LQR_Q_STATE
    r_input: float = LQR_R_INPUT
    sigma: float = field(init=False, default=0.0)

    def __post_init__(self) -> None:
        K = lqr_gain(self.A, self.b, self.C, self.tau_s, q_roll=self.q_roll, q_int=self.q_int,
                     q_state=self.q_state, r_input=self.r_input)
        self.K_x, self.k_i = K[:-1], float(K[-1])
        if self.K_x.shape != (4,):
            raise ValueError(f'the LQR is written for the 4-state model, got n = {self.K_x.size}')
        self.c_phi = np.asarray(self.C, dtype=float)[0]
        self._ss_gain = np.linalg.solve(np.eye(np.asarray(self.A).shape[0]) - self.A, self.b)
        self._ss_phi = float(self.c_phi @ self._ss_gain)
        # u = u_ss - K_x (x - x_ss) - k_i xi = -K_x x + u_r r - k_i xi, in floats.
        self._K_x = tuple(self.K_x.tolist())
        self._u_r = (1.0 + float(self.K_x @ self._ss_gain)) / self._ss_phi
        self._phi_x = tuple(self.c_phi.tolist())
        self._ref_r = tuple((np.asarray(self.C) @ self._ss_gain / self._ss_phi).tolist())
        self.reset()

    def reset(self) -> None:
        """Zero the integral."""
        self.xi = 0.0
        self.sigma = 0.0
        self.reference_outputs = (0.0, 0.0)     # (phi, psi) of x_ss(r) [deg]
        self._demanded = 0.0
        self._r = 0.0

    def closed_loop_poles(self) -> np.ndarray:
        """Eigenvalues of the full-state augmented closed loop."""
        A = np.asarray(self.A, dtype=float)
        n = A.shape[0]
        Aa = np.zeros((n + 1, n + 1))
        Aa[:n, :n] = A
        Aa[n, :n] = self.tau_s * self.c_phi
        Aa[n, n] = 1.0
        Ba = np.concatenate([self.b, [0.0]])
        return np.linalg.eigvals(Aa - np.outer(Ba, np.concatenate([self.K_x, [self.k_i]])))

    def command(self, x, roll_ref_deg: float = 0.0) -> float:
        """Demanded dD [deg] for the estimate x (4 floats) at this step."""
        x0, x1, x2, x3 = x
        r = roll_ref_deg
        k0, k1, k2, k3 = self._K_x
        c0, c1, c2, c3 = self._phi_x
        phi_r, psi_r = self._ref_r
        self.reference_outputs = (phi_r * r, psi_r * r)
        self.sigma = c0 * x0 + c1 * x1 + c2 * x2 + c3 * x3 - r
        self._r = r
        self._demanded = (self._u_r * r - (k0 * x0 + k1 * x1 + k2 * x2 + k3 * x3)
                          - self.k_i * self.xi)
        return self._demanded

    def applied(self, x, u_applied: float) -> None:
        """Advance the integral unless that pushes further into the limit."""
        diff = self._demanded - u_applied
        sat_dir = 0.0 if abs(diff) <= 1e-12 else math.copysign(1.0, diff)
        d_xi = self.tau_s * self.sigma
        # u changes by -k_i d_xi: skip when that moves u further past the limit.
        if not sat_dir * (-self.k_i * d_xi) > 0:
            self.xi += d_xi

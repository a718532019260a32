"""Discrete sliding-mode control with Gao's reaching law (paper Section 3.2).

Reaching law (17):  s(k+1) - s(k) = -q tau s(k) - eps tau sgn(s(k))
Control (19):       u = -(c^T b)^-1 [c^T A x - c^T x + q tau c^T x + eps tau sgn(c^T x)]

Beyond the paper, :class:`DisturbanceEstimatingDSMC` adds the one-step-delayed
matched-disturbance estimate of Su, Drakunov and Oezguener (2000), optionally low-pass
filtered as in Eun, Kim and Cho (1999), which removes the steady roll offset that a
constant matched disturbance leaves under Gao's law.

A roll reference r is followed by shifting the origin to the equilibrium
x_ss(r) = (I - A)^-1 b u_ss with C_phi x_ss = r (phi/dD DC gain); yaw then settles
where the single input puts it (psi is not independently controllable).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


class ReachingLawError(ValueError):
    """Reaching-law parameters violate eps > 0, q tau > 0, 1 - q tau > 0."""


@dataclass(frozen=True)
class GaoReachingLaw:
    """Gao's discrete reaching law (17) and its quasi-sliding-mode band.

    Parameters
    ----------
    q : float
        Exponential reaching rate [1/s].
    eps : float
        Switching gain [units of s per second].
    tau_s : float
        Sample period [s].
    """

    q: float = 0.4
    eps: float = 0.3
    tau_s: float = 0.2

    def __post_init__(self) -> None:
        q, eps, tau = self.q, self.eps, self.tau_s
        if not all(np.isfinite([q, eps, tau])):
            raise ReachingLawError('q, eps and tau must be finite')
        if not tau > 0:
            raise ReachingLawError(f'tau > 0 failed (tau = {tau})')
        if not eps > 0:
            raise ReachingLawError(f'eps > 0 failed (eps = {eps})')
        if not q * tau > 0:
            raise ReachingLawError(f'q*tau > 0 failed (q*tau = {q * tau})')
        if not 1 - q * tau > 0:
            raise ReachingLawError(f'1 - q*tau > 0 failed (1 - q*tau = {1 - q * tau})')

    @property
    def band_theory(self) -> float:
        """Gao's QSM band width 2 eps tau / (1 - q tau) (0.1304 for q=0.4, eps=0.3)."""
        return 2 * self.eps * self.tau_s / (1 - self.q * self.tau_s)

    @property
    def band_invariant(self) -> float:
        """Bound on |s| once s has changed sign: eps tau."""
        return self.eps * self.tau_s

    @property
    def cycle_amplitude(self) -> float:
        """Amplitude of the steady 2-cycle s = +-eps tau / (2 - q tau)."""
        return self.eps * self.tau_s / (2 - self.q * self.tau_s)

    def increment(self, s: float) -> float:
        """s(k+1) - s(k) demanded by the law."""
        return -self.q * self.tau_s * s - self.eps * self.tau_s * np.sign(s)


@dataclass
class DSMC:
    """Gao DSMC (19) on surface s = c^T (x - x_ss(r)).

    Parameters
    ----------
    A, b : ndarray
        Design model.
    C : ndarray, shape (2, n)
        Output matrix, used for the roll setpoint and the reference outputs.
    c : ndarray
        Switching vector.
    reaching : GaoReachingLaw
    """

    A: np.ndarray
    b: np.ndarray
    C: np.ndarray
    c: np.ndarray
    reaching: GaoReachingLaw

    def __post_init__(self) -> None:
        self.cb = float(self.c @ self.b)
        if abs(self.cb) < 1e-12:
            raise ValueError('c^T b = 0: the control law (19) is undefined')
        self._gain = np.linalg.solve(np.eye(self.A.shape[0]) - self.A, self.b)
        self.reset()

    def reset(self) -> None:
        """Forget the step history."""
        self.sigma = 0.0
        self.reference_outputs = np.zeros(2)

    def equivalent_control(self, e: np.ndarray) -> float:
        """Gao's control (19) for the error state e."""
        s = float(self.c @ e)
        rl = self.reaching
        self.sigma = s
        return -(self.c @ self.A @ e - s + rl.q * rl.tau_s * s
                 + rl.eps * rl.tau_s * np.sign(s)) / self.cb

    def _shift(self, roll_ref_deg: float) -> tuple[np.ndarray, float]:
        u_ss = roll_ref_deg / float(self.C[0] @ self._gain)
        x_ss = self._gain * u_ss
        self.reference_outputs = self.C @ x_ss
        return x_ss, u_ss

    def command(self, x: np.ndarray, roll_ref_deg: float = 0.0) -> float:
        """Demanded dD [deg] for the state (estimate) x at this step."""
        x_ss, u_ss = self._shift(roll_ref_deg)
        return u_ss + self.equivalent_control(x - x_ss)

    def applied(self, x: np.ndarray, u_applied: float) -> None:
        """The elevon difference actually applied at this step (after limits)."""


@dataclass
class DisturbanceEstimatingDSMC(DSMC):
    """Gao DSMC plus a one-step-delayed matched-disturbance estimate.

    d_hat(k) = (c^T b)^-1 c^T (x(k) - A x(k-1) - b u(k-1)), the disturbance that acted
    over the last sample (Su et al. 2000), low-pass filtered by
    d_f(k) = a d_f(k-1) + (1 - a) d_hat(k) when ``filter_pole`` a > 0 (Eun et al. 1999);
    u(k) = u_gao(k) - d_f(k).

    Parameters
    ----------
    filter_pole : float
        0 <= a < 1; 0 is the pure one-step-delayed estimate.
    """

    filter_pole: float = 0.0

    def __post_init__(self) -> None:
        if not 0.0 <= self.filter_pole < 1.0:
            raise ValueError(f'0 <= filter_pole < 1 failed (filter_pole = {self.filter_pole})')
        super().__post_init__()

    def reset(self) -> None:
        super().reset()
        self.d_hat = 0.0
        self._prev: tuple[np.ndarray, float] | None = None

    def command(self, x: np.ndarray, roll_ref_deg: float = 0.0) -> float:
        if self._prev is not None:
            x_prev, u_prev = self._prev
            raw = float(self.c @ (x - self.A @ x_prev - self.b * u_prev)) / self.cb
            a = self.filter_pole
            self.d_hat = a * self.d_hat + (1 - a) * raw
        return super().command(x, roll_ref_deg) - self.d_hat

    def applied(self, x: np.ndarray, u_applied: float) -> None:
        self._prev = (np.array(x, dtype=float), float(u_applied))

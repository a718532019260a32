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
        Design model (the 4-state model (5)).
    C : ndarray, shape (2, n)
        Output matrix, used for the roll setpoint and the reference outputs.
    c : ndarray
        Switching vector.
    reaching : GaoReachingLaw

    Notes
    -----
    With e = x - x_ss(r), x_ss(r) = g u_ss, g = (I - A)^-1 b, u_ss = r / (C_phi g), the
    control (19) is affine in x and r apart from the sgn term:

        s = c^T e = c^T x - s_r r,                              s_r = c^T g / (C_phi g)
        u = u_ss + k^T e - (eps tau / c^T b) sgn(s)
          = k^T x + u_r r - (eps tau / c^T b) sgn(s),  k^T = -(c^T A - (1 - q tau) c^T) / c^T b,
                                                        u_r = (1 - k^T g) / (C_phi g)

    so :meth:`command` evaluates two fixed rows in floats; :meth:`equivalent_control`
    keeps (19) as written.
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
        if self.A.shape != (4, 4):
            raise ValueError(f'the DSMC is written for the 4-state model, got A{self.A.shape}')
        self._gain = np.linalg.solve(np.eye(self.A.shape[0]) - self.A, self.b)
        rl = self.reaching
        ss_phi = float(self.C[0] @ self._gain)
        k = -(self.c @ self.A - (1 - rl.q * rl.tau_s) * self.c) / self.cb
        self._s_x = tuple(self.c.tolist())
        self._s_r = float(self.c @ self._gain) / ss_phi
        self._u_x = tuple(k.tolist())
        self._u_r = (1.0 - float(k @ self._gain)) / ss_phi
        self._u_sgn = rl.eps * rl.tau_s / self.cb
        self._ref_r = tuple((self.C @ self._gain / ss_phi).tolist())    # C x_ss(r) / r
        self.reset()

    def reset(self) -> None:
        """Forget the step history."""
        self.sigma = 0.0
        self.reference_outputs = (0.0, 0.0)     # (phi, psi) of x_ss(r) [deg]

    def equivalent_control(self, e: np.ndarray) -> float:
        """Gao's control (19) for the error state e, as written (numpy)."""
        s = float(self.c @ e)
        rl = self.reaching
        self.sigma = s
        return -(self.c @ self.A @ e - s + rl.q * rl.tau_s * s
                 + rl.eps * rl.tau_s * np.sign(s)) / self.cb

    def command(self, x, roll_ref_deg: float = 0.0) -> float:
        """Demanded dD [deg] for the state (estimate) x (4 floats) at this step."""
        x0, x1, x2, x3 = x
        r = roll_ref_deg
        c0, c1, c2, c3 = self._s_x
        k0, k1, k2, k3 = self._u_x
        s = c0 * x0 + c1 * x1 + c2 * x2 + c3 * x3 - self._s_r * r
        self.sigma = s
        phi_r, psi_r = self._ref_r
        self.reference_outputs = (phi_r * r, psi_r * r)
        sgn = 1.0 if s > 0.0 else (-1.0 if s < 0.0 else 0.0)
        return k0 * x0 + k1 * x1 + k2 * x2 + k3 * x3 + self._u_r * r - self._u_sgn * sgn

    def applied(self, x, u_applied: float) -> None:
        """Receive the elevon difference actually applied at this step (after limits)."""


@dataclass
class DisturbanceEstimatingDSMC(DSMC):
    """Gao DSMC plus a one-step-delayed matched-disturbance estimate.

    d_hat(k) = (c^T b)^-1 c^T (x(k) - A x(k-1) - b u(k-1)), the disturbance that acted
    over the last sample (Su et al. 2000), low-pass filtered by
    d_f(k) = a d_f(k-1) + (1 - a) d_hat(k) when ``filter_pole`` a > 0 (Eun et al. 1999);
    u(k) = u_gao(k) - d_f(k). The model part (c^T b)^-1 c^T (A x(k-1) + b u(k-1)) is
    formed when u(k-1) is applied.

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
        self._d_x = tuple((self.c / self.cb).tolist())
        self._d_prev = tuple((self.c @ self.A / self.cb).tolist())

    def reset(self) -> None:
        super().reset()
        self.d_hat = 0.0
        self._predicted: float | None = None   # (c^T b)^-1 c^T (A x(k-1) + b u(k-1))

    def command(self, x, roll_ref_deg: float = 0.0) -> float:
        if self._predicted is not None:
            x0, x1, x2, x3 = x
            c0, c1, c2, c3 = self._d_x
            raw = c0 * x0 + c1 * x1 + c2 * x2 + c3 * x3 - self._predicted
            a = self.filter_pole
            self.d_hat = a * self.d_hat + (1 - a) * raw
        return super().command(x, roll_ref_deg) - self.d_hat

    def applied(self, x, u_applied: float) -> None:
        x0, x1, x2, x3 = x
        p0, p1, p2, p3 = self._d_prev
        # c^T b / c^T b = 1: the input enters with unit weight.
        self._predicted = p0 * x0 + p1 * x1 + p2 * x2 + p3 * x3 + float(u_applied)

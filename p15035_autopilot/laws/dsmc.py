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
from functools import cached_property
import math
from typing import ClassVar

import numpy as np

from .law import AffineLaw
from ..model.declare import param
from ..model.plant import steady_state_gain
from ..model.surface import design_surface, SurfaceParams


class ReachingLawError(ValueError):
    """Reaching-law parameters violate eps > 0, q tau > 0, 1 - q tau > 0."""


@dataclass(frozen=True)
class GaoParams(SurfaceParams):
    """Parameters of Gao's DSMC: the sliding surface and the reaching law (17)."""

    q_per_s: float = param(0.4, unit='1/s', low=0.0, low_open=True, tune=(0.1, 4.5),
                           was=('q',),
                           why="Gao's exponential reaching rate q (17); 1 - q tau_s > 0 too")
    eps: float = param(0.3, low=0.0, low_open=True, tune=(0.01, 6.0),
                       why='Gao switching gain (17), in units of the sliding variable per '
                           'second')

    def check_with(self, tau_s: float) -> None:
        """1 - q tau > 0 (and the rest of Gao's conditions) with the sample period."""
        GaoReachingLaw(self.q_per_s, self.eps, tau_s)


@dataclass(frozen=True)
class DEParams(GaoParams):
    """Parameters of ``dsmc-de``: Gao's and the disturbance-estimate filter pole."""

    de_filter_pole: float = param(0.0, low=0.0, high=1.0, high_open=True, tune=(0.0, 0.95),
                                  why='low-pass pole of the one-step disturbance estimate '
                                      '(0: unfiltered); a pole at 1 never updates')


@dataclass(frozen=True)
class GaoReachingLaw:
    """Gao's discrete reaching law (17) and its quasi-sliding-mode band.

    Parameters
    ----------
    q_per_s : float
        Exponential reaching rate [1/s].
    eps : float
        Switching gain [units of s per second].
    tau_s : float
        Sample period [s].
    """

    q_per_s: float = 0.4
    eps: float = 0.3
    tau_s: float = 0.2

    def __post_init__(self) -> None:
        q, eps, tau = self.q_per_s, self.eps, self.tau_s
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
    def q(self) -> float:
        """Return q [1/s] (the paper's symbol)."""
        return self.q_per_s

    @property
    def band_theory(self) -> float:
        """Gao's QSM band width 2 eps tau / (1 - q tau) (0.1304 for q=0.4, eps=0.3)."""
        return 2 * self.eps * self.tau_s / (1 - self.q_per_s * self.tau_s)

    @property
    def band_invariant(self) -> float:
        """Bound on |s| once s has changed sign: eps tau."""
        return self.eps * self.tau_s

    @property
    def cycle_amplitude(self) -> float:
        """Amplitude of the steady 2-cycle s = +-eps tau / (2 - q tau)."""
        return self.eps * self.tau_s / (2 - self.q_per_s * self.tau_s)

    def increment(self, s: float) -> float:
        """s(k+1) - s(k) demanded by the law."""
        return -self.q_per_s * self.tau_s * s - self.eps * self.tau_s * np.sign(s)


@dataclass(frozen=True, eq=False)
class DSMC(AffineLaw):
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

    Notes
    -----
    The roll reference r moves the origin to x_ss(r) = g u_ss, g = (I - A)^-1 b,
    u_ss = r / (C_phi g), and (19) acts on e = x - x_ss(r). Everything but the switching
    term is linear (:meth:`linear`); :meth:`control` adds -(eps tau / c^T b) sgn(s).
    """

    name: ClassVar[str] = 'dsmc'
    Params: ClassVar[type] = GaoParams
    outputs: ClassVar[tuple] = (('u_linear', None),)

    A: np.ndarray
    b: np.ndarray
    C: np.ndarray
    c: np.ndarray
    reaching: GaoReachingLaw

    @classmethod
    def from_config(cls, config, model) -> 'DSMC':
        """Build from an AutopilotConfig (its tau_s and ``gains``, a :class:`GaoParams`)."""
        p = config.gains
        return cls(model.A, model.b, model.C,
                   design_surface(p.surface, model.A, model.b, p.sliding_poles),
                   GaoReachingLaw(p.q_per_s, p.eps, config.tau_s))

    def __post_init__(self) -> None:
        if abs(self.cb) < 1e-12:
            raise ValueError('c^T b = 0: the control law (19) is undefined')
        self.rows      # derive now: a design that cannot be built fails here

    @cached_property
    def cb(self) -> float:
        """c^T b."""
        return float(self.c @ self.b)

    @cached_property
    def steady_state_gain(self) -> np.ndarray:
        """Return g = (I - A)^-1 b, the equilibrium state per unit of constant dD."""
        return steady_state_gain(self.A, self.b)

    def linear(self, x, memory, r):
        """s, C x_ss(r) and (19) without its switching term, as the paper writes it."""
        g = self.steady_state_gain
        u_ss = r / float(self.C[0] @ g)
        x_ss = g * u_ss
        e = x - x_ss
        s = self.c @ e
        q, tau = self.reaching.q_per_s, self.reaching.tau_s
        u = u_ss - (self.c @ self.A @ e - s + q * tau * s) / self.cb            # (19)
        phi_ref, psi_ref = self.C @ x_ss
        return s, phi_ref, psi_ref, u

    @cached_property
    def switching_gain(self) -> float:
        """Return eps tau / c^T b, the weight of sgn(s) in (19)."""
        return self.reaching.eps * self.reaching.tau_s / self.cb

    def control(self, lin, memory, r, ops):
        """(19): the linear part minus (eps tau / c^T b) sgn(s)."""
        return lin.u_linear - self.switching_gain * ops.sign(lin.sigma), None


@dataclass(frozen=True, eq=False)
class DisturbanceEstimatingDSMC(DSMC):
    """Gao DSMC plus a one-step-delayed matched-disturbance estimate.

    d_hat(k) = (c^T b)^-1 c^T (x(k) - A x(k-1) - b u(k-1)), the disturbance that acted
    over the last sample (Su et al. 2000), low-pass filtered by
    d_f(k) = a d_f(k-1) + (1 - a) d_hat(k) when ``filter_pole`` a > 0 (Eun et al. 1999);
    u(k) = u_gao(k) - d_f(k). The model part (c^T b)^-1 c^T (A x(k-1) + b u(k-1)) is
    formed when u(k-1) is applied; the first sample after a reset has no estimate.

    Parameters
    ----------
    filter_pole : float
        0 <= a < 1; 0 is the pure one-step-delayed estimate.
    """

    name: ClassVar[str] = 'dsmc-de'
    Params: ClassVar[type] = DEParams
    outputs: ClassVar[tuple] = (('u_linear', None), ('d_now', None), ('d_model', None))
    memory: ClassVar[tuple] = (('d_hat', None), ('predicted', None), ('started', None))

    filter_pole: float = 0.0

    @classmethod
    def from_config(cls, config, model) -> 'DisturbanceEstimatingDSMC':
        """Build from an AutopilotConfig (Gao's parameters and the filter pole)."""
        gao = DSMC.from_config(config, model)
        return cls(gao.A, gao.b, gao.C, gao.c, gao.reaching,
                   filter_pole=config.gains.de_filter_pole)

    def __post_init__(self) -> None:
        a = self.filter_pole
        if not (math.isfinite(a) and 0.0 <= a < 1.0):
            raise ValueError(f'0 <= de_filter_pole < 1 failed (de_filter_pole = {a})')
        super().__post_init__()

    def linear(self, x, memory, r):
        """Gao's linear part, (c^T b)^-1 c^T x(k) and (c^T b)^-1 c^T A x(k)."""
        return (*super().linear(x, memory, r), self.c @ x / self.cb,
                self.c @ self.A @ x / self.cb)

    def control(self, lin, memory, r, ops):
        """u_gao(k) - d_f(k); the estimate is returned for :meth:`advance`."""
        raw = memory.started * (lin.d_now - memory.predicted)
        a = self.filter_pole
        d_f = a * memory.d_hat + (1 - a) * raw
        u_gao, _ = super().control(lin, memory, r, ops)
        return u_gao - d_f, d_f

    def advance(self, lin, memory, pending, demanded, applied, ops):
        """Remember d_f(k) and (c^T b)^-1 c^T (A x(k) + b u(k)) (c^T b / c^T b = 1)."""
        return pending, lin.d_model + applied, 1.0

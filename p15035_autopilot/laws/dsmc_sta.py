"""Discrete super-twisting DSMC: implicit proportional term, integral on the measured s.

The sliding surface is the paper's (regular form, poles placed on the design model:
s(k) = c^T (x_hat(k) - x_ss(r))), the equivalent control is Gao's linear part with the
Kalman filter's matched-disturbance estimate (as ``dsmc-kf``), and the reaching law is a
super-twisting algorithm (Levant 1993) in place of Gao's sgn(s), discretised as follows::

    v(k)    = v(k-1) - tau k2 sat(s(k) / boundary_layer)          (explicit, measured s)
    z(k)    = (1 - q tau) s(k) + tau v(k)
    s+(k)   : s+ + tau k1 |s+|^(1/2) sgn(s+) = z                  (backward Euler)
            = sgn(z) w^2,  w = (-tau k1 + sqrt(tau^2 k1^2 + 4 |z|)) / 2
    u(k)    = u_kf,lin(k) + (s+(k) - (1 - q tau) s(k)) / c^T b

so that on the design model s(k+1) = s+(k). The proportional term -k1 |s|^(1/2) sgn(s)
is taken at the next sample (implicit, as Acary and Brogliato 2010 and Brogliato,
Polyakov and Efimov 2020 discretise set-valued sliding-mode terms): the implicit step
never overshoots s = 0, so the proportional term adds no numerical chattering at any
gain. The integral v is the super-twisting term that absorbs what the disturbance
estimate misses (a moving disturbance, the estimate's lag); it integrates the *measured*
s (an implicit integral of the planned s+ would not see the disturbance), saturated by
a boundary layer (0: sgn), and stops integrating while the mixer limits the command
(conditional integration, no wind-up).

Assumptions: the disturbance is matched (in the range of b, as the robust set's
mismatch and a matched gust are) and its rate bounded, |d_dot| <= L with k2 > L in
units of s per s^2 for the continuous algorithm's finite-time convergence; with a
sample of 0.2 s the loop reaches an O(tau^2) band, not s = 0. With a constant
disturbance and boundary_layer > 0 the equilibrium has s = 0 exactly (sat(0) = 0 keeps v
constant). Unmatched perturbations (the roll-angle gust) are rejected only through the
surface. k1, k2, q, the sliding poles, the layer and the Kalman disturbance variance are
the design parameters, tuned like every other law's.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import ClassVar

from .dsmc_kf import KalmanDisturbanceDSMC, KFParams
from ..model.declare import param


@dataclass(frozen=True)
class STAParams(KFParams):
    """Parameters of ``dsmc-sta``: dsmc-kf's (eps unused) and the super-twisting gains."""

    eps: float = param(0.3, low=0.0, low_open=True,
                       why="Gao's switching gain: not used by dsmc-sta (kept for Gao's "
                           'conditions); not tuned')
    sta_k1: float = param(1.0, low=0.0, low_open=True, tune=(1e-2, 10.0), tune_log=True,
                          why='super-twisting proportional gain k1 (implicit), in units of '
                              's^(1/2) per second')
    sta_k2: float = param(0.5, low=0.0, tune=(1e-3, 10.0), tune_log=True,
                          why='super-twisting integral gain k2, in units of s per second '
                              'squared (0: no integral)')


@dataclass(frozen=True, eq=False)
class SuperTwistingDSMC(KalmanDisturbanceDSMC):
    """Super-twisting reaching law on the paper's surface (see the module docstring).

    Parameters
    ----------
    k1 : float
        Proportional gain [s^(1/2) / s], > 0.
    k2 : float
        Integral gain [s / s^2], >= 0.
    """

    name: ClassVar[str] = 'dsmc-sta'
    Params: ClassVar[type] = STAParams
    memory: ClassVar[tuple] = (('v', None),)

    k1: float = 1.0
    k2: float = 0.5

    @classmethod
    def from_config(cls, config, model) -> 'SuperTwistingDSMC':
        """Build from an AutopilotConfig (dsmc-kf's fields, sta_k1 and sta_k2)."""
        kf = KalmanDisturbanceDSMC.from_config(config, model)
        return cls(kf.A, kf.b, kf.C, kf.c, kf.reaching, boundary_layer=kf.boundary_layer,
                   k1=config.gains.sta_k1, k2=config.gains.sta_k2)

    def __post_init__(self) -> None:
        for name, ok in (('sta_k1 > 0', self.k1 > 0.0), ('sta_k2 >= 0', self.k2 >= 0.0)):
            v = self.k1 if name.startswith('sta_k1') else self.k2
            if not (ok and math.isfinite(v)):
                raise ValueError(f'{name} failed ({name.split()[0]} = {v!r})')
        super().__post_init__()

    def control(self, lin, memory, r, ops):
        """u(k) of the module docstring; v(k) is pending for :meth:`advance`."""
        s = lin.sigma
        tau = self.reaching.tau_s
        decay = 1.0 - self.reaching.q_per_s * tau
        w = self.boundary_layer
        switch = ops.sign(s) if w == 0.0 else ops.clip(s / w, -1.0, 1.0)
        v = memory.v - tau * self.k2 * switch
        z = decay * s + tau * v
        a = tau * self.k1
        root = 0.5 * (-a + (a * a + 4.0 * ops.abs(z)) ** 0.5)
        s_next = ops.sign(z) * root * root
        return lin.u_linear + (s_next - decay * s) / self.cb, v

    def advance(self, lin, memory, pending, demanded, applied, ops):
        """Keep v(k) unless the mixer limited the command (then v(k-1))."""
        return (ops.where(ops.abs(demanded - applied) > 1e-9, memory.v, pending),)

"""dsmc-kf on an innovation-adaptive Kalman filter: the disturbance bandwidth follows the data.

Why: on the battery the families split into two camps by one number, the random-walk
variance Q_d of the filter's matched-disturbance state. On development draws (seed 999,
200 runs per family) dsmc-kf's tuned set with Q_d x 10 wins the step, gust, fast sine
and every turbulence family, and with Q_d x 0.1 it is within 1.5 points of the best
law under noise and near PID on the constant families; each loses 25-50 points on the
other camp. A fixed Q_d sits between them. This law keeps dsmc-kf's control and runs
its own filter whose gain is scheduled on Q_d from the filter's innovation sequence.

Filter (Mehra 1970's optimality test turned into an adaptation law). With the
augmented model of :mod:`~p15035_autopilot.laws.kalman_gain` and gains L_j of the DARE
at Q_j = Q_d 10^(s_j), s_j on a half-decade grid over +-``adapt_span_dec`` decades
(designed once), the filter state e, the innovation nu and a table position t(k)::

    prior(k) = A e(k-1) + b u(k-1),      nu(k) = y(k) - C prior(k)
    e(k)     = prior(k) + sum_j h_j(t(k-1)) L_j nu(k)      (h_j: hat functions, L(t)
                                                            piecewise linear in t)
    c0(k)    = l c0(k-1) + (1 - l) nu(k)^T nu(k)
    c1(k)    = l c1(k-1) + (1 - l) nu(k)^T nu(k-1)         (l = exp(-tau / window))
    rho(k)   = c1(k) / c0(k)
    t(k)     = clip(t(k-1) + gamma (rho(k) - rho_0), 0, M - 1)

For the optimal steady-state filter of a correct model the innovations are white
(Mehra 1970, Kailath 1968), rho = 0. A disturbance that moves faster than the random
walk of the current Q_j leaves a slowly varying residual in nu (rho > 0: move to larger
Q_d, a faster d_hat); a Q_j larger than the data need makes the filter chase the
output noise and its innovations anticorrelated (rho < 0: move to smaller Q_d). The
schedule integrates the EWMA lag-1 correlation (window ``adapt_window_s``) at the rate
``adapt_rate`` gamma [table steps per sample per unit of rho] towards ``adapt_target``
rho_0 (0: white). It is a gain schedule over precomputed DARE solutions rather than
Sage-Husa's recursive covariance update, so every run costs the same few rows
(batchable) and the gain is always a convex combination of two stable designs.

Control: dsmc-kf's (Gao's (19) with a boundary layer and -d_hat in the equivalent
control) on this filter's x_hat and d_hat.

Where the filter's input comes from: the law receives the configured ``kalman``
estimator's [x_hat; d_hat] (that filter is the one of dsmc-kf and runs unchanged). With
its own copy of that filter's previous state the law recovers the innovation exactly,
nu_b(k) = (O L)^+ (O e_b(k) - O prior_b(k)) (O L has full column rank 2; O selects the
states the estimator hands out; a hidden disturbance-rate state is carried in the copy),
and from it y(k) = C prior_b(k) + nu_b(k). So the adaptive filter needs no change to the
estimator protocol, and the fixed filter's sliding variable is what ``sigma`` (the
published s) reports; the law's own s is used inside :meth:`control`.

Assumptions: a matched disturbance (dsmc-kf's); the output noise white (the lag-1
correlation then measures the filter's mismatch, not the noise); the model's mismatch
shows in nu like a disturbance, so a heavy mismatch also raises Q_d (the estimate of
the lumped matched disturbance, which is what the law compensates). A measurement delay
the model does not have colours nu too (it reads as a moving disturbance). The EWMA
sees the reference step's transient; t starts at the configured Q_d.

``adapt_rate`` 0 is ``dsmc-kf`` exactly (no own filter; the rows and the control are
dsmc-kf's), and so is the law on the ``true`` or ``reconstruct`` estimator or without
the disturbance state (``disturbance_var_deg2`` 0): there is no filter to schedule.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
import math
from typing import ClassVar

import numpy as np

from .dsmc import DSMC
from .dsmc_kf import KalmanDisturbanceDSMC, KFParams
from .kalman_gain import kalman_design
from ..model.declare import param

POINTS_PER_DECADE = 2
"""Gain-table density: the table holds Q_d 10^(j / 2), a half decade apart."""


@dataclass(frozen=True)
class AKFParams(KFParams):
    """Parameters of ``dsmc-akf``: dsmc-kf's and the innovation-driven schedule."""

    adapt_rate: float = param(0.05, low=0.0, high=2.0, tune=(0.0, 0.4),
                              why='table steps per sample per unit of the innovation lag-1 '
                                  'correlation (0: dsmc-kf exactly)')
    adapt_window_s: float = param(10.0, unit='s', low=0.0, low_open=True, tune=(2.0, 40.0),
                                  tune_log=True,
                                  why='time constant of the EWMA innovation correlation')
    adapt_target: float = param(0.0, low=-0.9, high=0.9, tune=(-0.3, 0.3),
                                why='lag-1 innovation correlation the schedule steers to '
                                    '(0: white innovations, the optimal filter)')
    adapt_span_dec: float = param(2.0, low=0.5, high=4.0,
                                  why='decades of disturbance variance either side of '
                                      'disturbance_var_deg2 in the gain table')


@dataclass(frozen=True, eq=False)
class AdaptiveKalmanDSMC(KalmanDisturbanceDSMC):
    """dsmc-kf on the innovation-adaptive filter of the module docstring.

    Parameters
    ----------
    base : KalmanDesign or None
        The configured estimator's design (None: adaptation off, the law is dsmc-kf).
    table : ndarray, shape (M, m, 2)
        Gains L_j of the schedule, Q_d ascending.
    adapt_rate : float
        gamma >= 0 [table steps per sample].
    adapt_pole : float
        EWMA pole l = exp(-tau / window), 0 <= l < 1.
    adapt_target : float
        rho_0.
    """

    name: ClassVar[str] = 'dsmc-akf'
    Params: ClassVar[type] = AKFParams

    base: object = None
    table: np.ndarray | None = None
    adapt_rate: float = 0.0
    adapt_pole: float = 0.0
    adapt_target: float = 0.0

    @classmethod
    def from_config(cls, config, model) -> 'AdaptiveKalmanDSMC':
        """Build from an AutopilotConfig: dsmc-kf's design, the configured filter, the table."""
        kf = KalmanDisturbanceDSMC.from_config(config, model)
        p, v = config.gains, config.kalman
        parts = {}
        # Without the Kalman filter's disturbance state there is nothing to schedule:
        # the law is dsmc-kf (as dsmc-kf is Gao's without a d_hat).
        if (p.adapt_rate > 0.0 and config.estimator == 'kalman'
                and v.disturbance_var_deg2 > 0.0):
            base = kalman_design(model, v.process_var_deg2, v.measurement_var_deg2,
                                 v.disturbance_var_deg2, v.disturbance_rate_var_deg2)
            half = int(round(p.adapt_span_dec * POINTS_PER_DECADE))
            table = np.array([kalman_design(
                model, v.process_var_deg2, v.measurement_var_deg2,
                v.disturbance_var_deg2 * 10.0 ** (j / POINTS_PER_DECADE),
                v.disturbance_rate_var_deg2).gain for j in range(-half, half + 1)])
            parts.update(base=base, table=table, adapt_rate=p.adapt_rate,
                         adapt_pole=math.exp(-config.tau_s / p.adapt_window_s),
                         adapt_target=p.adapt_target)
        return cls(kf.A, kf.b, kf.C, kf.c, kf.reaching, boundary_layer=kf.boundary_layer,
                   **parts)

    def __post_init__(self) -> None:
        if self.adapting:
            m = self.base.size
            ok = (self.table is not None and self.table.ndim == 3 and self.table.shape[0] % 2
                  and self.table.shape[1:] == (m, 2) and 0.0 <= self.adapt_pole < 1.0
                  and math.isfinite(self.adapt_rate) and math.isfinite(self.adapt_target))
            if not ok:
                raise ValueError('dsmc-akf: an odd table of (m, 2) gains, 0 <= adapt_pole < 1 '
                                 'and a finite rate and target needed')
            observed = self.base.gain[:self.n + 1]
            if np.linalg.matrix_rank(observed) < 2:
                raise ValueError('dsmc-akf: the innovation cannot be recovered from the '
                                 'estimate (rank of the observed gain < 2)')
        super().__post_init__()

    @property
    def adapting(self) -> bool:
        """Whether the schedule is on (adapt_rate > 0)."""
        return self.adapt_rate > 0.0

    @cached_property
    def points(self) -> int:
        """Table size M (the centre, index (M - 1) / 2, is the configured Q_d)."""
        return self.table.shape[0]

    @property
    def outputs(self) -> tuple:
        """dsmc-kf's u_linear; adapting, also the terms the filter update needs."""
        if not self.adapting:
            return (('u_linear', None),)
        m, M = self.base.size, self.points
        return (('u_linear', None), ('e_base', m), ('prior', m), ('nu', 2),
                ('sigma_prior', None), ('u_prior', None), ('gain_nu', M * m),
                ('gain_sigma', M), ('gain_u', M))

    @property
    def memory(self) -> tuple:
        """Nothing off; adapting, the two filters, u(k-1), nu(k-1) and the schedule."""
        if not self.adapting:
            return ()
        m = self.base.size
        return (('e_base', m), ('u_prev', None), ('e_own', m), ('nu_prev', 2),
                ('c0', None), ('c1', None), ('t', None))

    @cached_property
    def _recover(self) -> np.ndarray:
        """(O L_b)^+: the base filter's innovation from its correction of x_hat, d_hat."""
        return np.linalg.pinv(self.base.gain[:self.n + 1])

    def start(self, x_hat):
        """Both filters at 0 before the first sample (the estimator's start), t at Q_d."""
        if not self.adapting:
            return ()
        m = self.base.size
        power = float(np.trace(self.base.innovation_covariance))
        return ((0.0,) * (2 * m + 1 + 2)
                + (power, 0.0, float((self.points - 1) // 2)))

    def _gao(self, x, r):
        """Gao's linear part on a filter state x (its d in x[n]): (s, u_linear - d)."""
        s, _, _, u = DSMC.linear(self, x[:self.n], None, r)
        return s, u - x[self.n]

    def linear(self, x, memory, r):
        """dsmc-kf's rows, and adapting the filter terms of the module docstring."""
        base = KalmanDisturbanceDSMC.linear(self, x, memory, r)
        if not self.adapting:
            return base
        d, n, m = self.base, self.n, self.base.size
        e_b, u_p, e_o = memory[:m], memory[m], memory[m + 1:2 * m + 1]
        prior_b = d.A @ e_b + d.b * u_p
        nu_b = self._recover @ (x[:n + 1] - prior_b[:n + 1])
        y = d.C @ prior_b + nu_b
        prior = d.A @ e_o + d.b * u_p
        nu = y - d.C @ prior
        s_prior, u_prior = self._gao(prior, r)
        corrections = [L @ nu for L in self.table]
        gains = [self._gao(c, 0.0) for c in corrections]
        return (*base, prior_b + d.gain @ nu_b, prior, nu, s_prior, u_prior,
                np.concatenate(corrections), [g[0] for g in gains], [g[1] for g in gains])

    def control(self, lin, memory, r, ops):
        """dsmc-kf's control on the scheduled filter's estimate; the next memory as pending."""
        if not self.adapting:
            return KalmanDisturbanceDSMC.control(self, lin, memory, r, ops)
        m, M, t = self.base.size, self.points, memory.t
        weights = [ops.clip(1.0 - ops.abs(t - j), 0.0, 1.0) for j in range(M)]
        gain_nu = self.block(lin, 'gain_nu')
        gain_sigma, gain_u = self.block(lin, 'gain_sigma'), self.block(lin, 'gain_u')
        s, u_lin = lin.sigma_prior, lin.u_prior
        e_own = list(self.block(lin, 'prior'))
        for j, w in enumerate(weights):
            s = s + w * gain_sigma[j]
            u_lin = u_lin + w * gain_u[j]
            for i in range(m):
                e_own[i] = e_own[i] + w * gain_nu[j * m + i]
        bl = self.boundary_layer
        switch = ops.sign(s) if bl == 0.0 else ops.clip(s / bl, -1.0, 1.0)
        u = u_lin - self.switching_gain * switch
        nu0, nu1 = lin.nu0, lin.nu1
        a = self.adapt_pole
        c0 = a * memory.c0 + (1.0 - a) * (nu0 * nu0 + nu1 * nu1)
        c1 = a * memory.c1 + (1.0 - a) * (nu0 * memory.nu_prev0 + nu1 * memory.nu_prev1)
        rho = c1 / c0
        t_next = ops.clip(t + self.adapt_rate * (rho - self.adapt_target), 0.0, M - 1.0)
        return u, (e_own, nu0, nu1, c0, c1, t_next)

    def advance(self, lin, memory, pending, demanded, applied, ops):
        """Keep the base filter's state, the applied u(k), the own filter and the schedule."""
        if not self.adapting:
            return memory
        e_own, nu0, nu1, c0, c1, t_next = pending
        return (*self.block(lin, 'e_base'), applied, *e_own, nu0, nu1, c0, c1, t_next)

"""dsmc-kf on an innovation-adaptive Kalman filter: the disturbance bandwidth follows the data.

Why: on the battery the families split into two camps by one number, the random-walk
variance Q_d of the filter's matched-disturbance state. On development draws (seed 999,
200 runs per family) dsmc-kf's tuned set with Q_d x 10 wins the step, gust, fast sine
and every turbulence family, and with Q_d x 0.1 it is within 1.5 points of the best
law under noise and near PID on the constant families; each loses 25-50 points on the
other camp. A fixed Q_d sits between them. This law keeps dsmc-kf's control and runs
its own filter, whose gain is scheduled on Q_d by how far its disturbance estimate
moves beyond what the output noise alone would make it move.

Filter. With the augmented model of :mod:`~p15035_autopilot.laws.kalman_gain` and the
DARE gains L_j at Q_j = Q_d 10^(j / 2), j = -2 span .. 2 span (``adapt_span_dec``
decades either side, designed once), M of them, the filter state e, its innovation nu
and a table position t::

    prior(k) = A e(k-1) + b u(k-1),      nu(k) = y(k) - C prior(k)
    e(k)     = prior(k) + sum_j h_j(t(k-1)) L_j nu(k)      (h_j: hat functions, so L(t)
                                                            is piecewise linear in t)

Schedule (covariance matching in the spirit of Mehra 1972 and Myers & Tapley 1976:
compare a measured second moment with the one the model predicts). For each L_j the
design gives z0_j, the steady variance of d_hat per unit of innovation power when white
output noise alone drives the filter (a discrete Lyapunov equation, :func:`noise_ratio`).
With l = exp(-tau / ``adapt_window_s``) and z0(t) = sum_j h_j(t) z0_j::

    mean(k)  = l mean(k-1) + (1 - l) d_hat(k)
    var(k)   = l var(k-1)  + (1 - l) (d_hat(k) - mean(k))^2       (how d_hat moves)
    expd(k)  = l expd(k-1) + (1 - l) z0(t(k-1)) nu(k)^T nu(k)     (what noise explains)
    z(k)     = var(k) / (expd(k) + 1e-4 expd_0)          (expd_0: the start value)
    w(k)     = a c (z(k) - z_h) / (z(k) + z_h),           c = (M - 1) / 2
    t(k)     = c + w(k) (w < 0),   c + a_up w(k) (w > 0)

z is a disturbance-to-noise ratio of the estimate: about 1 under output noise alone,
whatever its level (the innovation power measures the noise, Mohamed & Schwarz 1999's
innovation-based estimate), and large when d moves (a sine, a gust, turbulence). At
z = z_h (``adapt_snr_half``) the filter is the configured one; a (``adapt_authority``)
is the fraction of the table's half span the schedule may use, and a_up
(``adapt_authority_up``) the share of it on the fast side (faster rejection of a moving
disturbance costs control activity: total variation). Both moments are
averaged alike, so t(k) is as smooth as the statistics (an unsmoothed z0(t) in the
denominator made t flip between the table's ends from one sample to the next).

Tried first and not kept (commit a88849c): Mehra's whiteness test as the adaptation
law, t integrating the EWMA lag-1 innovation correlation towards 0. It raised Q_d in
turbulence (moderate P95 RMS 2.67 -> 2.14 deg on seed 999) but lowered it on the fast
sine (67 -> 60 %: the estimation-optimal Q_d is not the control-optimal one, which is
larger), and an unmodelled measurement delay colours the innovations positively at any
Q_d, so the schedule ran away to the largest gain and the loop went unstable
(delay_jitter P95 RMS 8 deg).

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

Assumptions: a matched disturbance (dsmc-kf's); white output noise of equal variance
on phi and psi (z0 is computed for it); the model mismatch shows in d_hat like a
disturbance, so a plant far from the design model also moves the schedule (what d_hat
estimates is the lumped matched disturbance, which is what the law compensates). A
measurement delay the model does not have moves d_hat too (the loop's own oscillation)
and raises z; unlike the whiteness rule this does not feed on itself, because a faster
filter raises the noise-explained variance expd with it. t starts at the configured Q_d
and the EWMAs at their noise-only values.

``adapt_authority`` 0 is ``dsmc-kf`` exactly (no own filter; the rows and the control
are dsmc-kf's), and so is the law on the ``true`` or ``reconstruct`` estimator or
without the disturbance state (``disturbance_var_deg2`` 0): there is no filter to
schedule.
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
from .law import FLOAT_OPS
from ..model.declare import param

POINTS_PER_DECADE = 2
"""Gain-table density: the table holds Q_d 10^(j / 2), a half decade apart."""


@dataclass(frozen=True)
class AKFParams(KFParams):
    """Parameters of ``dsmc-akf``: dsmc-kf's and the innovation-driven schedule."""

    adapt_authority: float = param(1.0, low=0.0, high=1.0, tune=(0.0, 1.0),
                                   why='fraction of the gain table the schedule may use either '
                                       'side of disturbance_var_deg2 (0: dsmc-kf exactly)')
    adapt_authority_up: float = param(1.0, low=0.0, high=1.0, tune=(0.0, 1.0),
                                      why='the same towards larger disturbance variances, as a '
                                          'fraction of adapt_authority (the fast side buys '
                                          'disturbance rejection with control activity)')
    adapt_window_s: float = param(5.0, unit='s', low=0.0, low_open=True, tune=(1.0, 30.0),
                                  tune_log=True,
                                  why='time constant of the EWMA statistics of the schedule')
    adapt_snr_half: float = param(1.5, low=0.0, low_open=True, tune=(0.3, 30.0),
                                  tune_log=True,
                                  why='disturbance-to-noise ratio z of d_hat at which the '
                                      'schedule sits at disturbance_var_deg2')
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
    noise_ratio : ndarray, shape (M,)
        z0_j: variance of d_hat per unit of innovation power when only white output
        noise drives filter j.
    authority : float
        a, 0 <= a <= 1 (0: adaptation off).
    authority_up : float
        a_up, 0 <= a_up <= 1: the fast side's share of a.
    adapt_pole : float
        EWMA pole l = exp(-tau / window), 0 <= l < 1.
    snr_half : float
        z_h > 0.
    """

    name: ClassVar[str] = 'dsmc-akf'
    Params: ClassVar[type] = AKFParams

    base: object = None
    table: np.ndarray | None = None
    noise_ratio: np.ndarray | None = None
    authority: float = 0.0
    authority_up: float = 1.0
    adapt_pole: float = 0.0
    snr_half: float = 1.0

    @classmethod
    def from_config(cls, config, model) -> 'AdaptiveKalmanDSMC':
        """Build from an AutopilotConfig: dsmc-kf's design, the configured filter, the table."""
        kf = KalmanDisturbanceDSMC.from_config(config, model)
        p, v = config.gains, config.kalman
        parts = {}
        # Without the Kalman filter's disturbance state there is nothing to schedule:
        # the law is dsmc-kf (as dsmc-kf is Gao's without a d_hat).
        if (p.adapt_authority > 0.0 and config.estimator == 'kalman'
                and v.disturbance_var_deg2 > 0.0):
            base = kalman_design(model, v.process_var_deg2, v.measurement_var_deg2,
                                 v.disturbance_var_deg2, v.disturbance_rate_var_deg2)
            half = int(round(p.adapt_span_dec * POINTS_PER_DECADE))
            designs = [kalman_design(
                model, v.process_var_deg2, v.measurement_var_deg2,
                v.disturbance_var_deg2 * 10.0 ** (j / POINTS_PER_DECADE),
                v.disturbance_rate_var_deg2) for j in range(-half, half + 1)]
            parts.update(base=base, table=np.array([d.gain for d in designs]),
                         noise_ratio=np.array([noise_ratio(d, model.n, v.measurement_var_deg2)
                                               for d in designs]),
                         authority=p.adapt_authority, authority_up=p.adapt_authority_up,
                         adapt_pole=math.exp(-config.tau_s / p.adapt_window_s),
                         snr_half=p.adapt_snr_half)
        return cls(kf.A, kf.b, kf.C, kf.c, kf.reaching, boundary_layer=kf.boundary_layer,
                   **parts)

    def __post_init__(self) -> None:
        if self.adapting:
            m = self.base.size
            ok = (self.table is not None and self.table.ndim == 3 and self.table.shape[0] % 2
                  and self.table.shape[1:] == (m, 2) and 0.0 <= self.adapt_pole < 1.0
                  and self.authority <= 1.0 and 0.0 <= self.authority_up <= 1.0
                  and self.snr_half > 0.0
                  and self.noise_ratio is not None
                  and self.noise_ratio.shape == self.table.shape[:1]
                  and np.all(self.noise_ratio > 0.0))
            if not ok:
                raise ValueError('dsmc-akf: an odd table of (m, 2) gains with positive noise '
                                 'ratios, 0 <= adapt_pole < 1, authority <= 1 and a positive '
                                 'snr_half needed')
            observed = self.base.gain[:self.n + 1]
            if np.linalg.matrix_rank(observed) < 2:
                raise ValueError('dsmc-akf: the innovation cannot be recovered from the '
                                 'estimate (rank of the observed gain < 2)')
        super().__post_init__()

    @property
    def adapting(self) -> bool:
        """Whether the schedule is on (authority > 0)."""
        return self.authority > 0.0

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
        """Nothing off; adapting, the two filters, u(k-1), the statistics and t."""
        if not self.adapting:
            return ()
        m = self.base.size
        return (('e_base', m), ('u_prev', None), ('e_own', m), ('noise_var', None),
                ('d_mean', None), ('d_var', None), ('t', None))

    @cached_property
    def _at(self) -> dict:
        """Slices of lin holding each vector output (read every sample)."""
        names = self.rows.names
        return {name: slice(names.index(f'{name}0'), names.index(f'{name}0') + size)
                for name, size in self.outputs if size is not None}

    @cached_property
    def _noise_ratio(self) -> tuple:
        """z0_j as floats."""
        return tuple(float(v) for v in self.noise_ratio)

    @cached_property
    def variance_floor(self) -> float:
        """1e-4 of the centre filter's noise-only d_hat variance [deg^2]."""
        c = (self.points - 1) // 2
        return 1e-4 * float(self.noise_ratio[c] * np.trace(self.base.innovation_covariance))

    @cached_property
    def _recover(self) -> np.ndarray:
        """(O L_b)^+: the base filter's innovation from its correction of x_hat, d_hat."""
        return np.linalg.pinv(self.base.gain[:self.n + 1])

    def start(self, x_hat):
        """Both filters at 0 before the first sample (the estimator's start), t at Q_d."""
        if not self.adapting:
            return ()
        m, c = self.base.size, (self.points - 1) // 2
        power = float(np.trace(self.base.innovation_covariance))
        # Noise-only statistics of the centre filter: z = 1.
        expected = float(self.noise_ratio[c]) * power
        return (0.0,) * (2 * m + 1) + (expected, 0.0, expected, float(c))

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
        at = self._at
        gain_nu = lin[at['gain_nu']]
        gain_sigma, gain_u = lin[at['gain_sigma']], lin[at['gain_u']]
        s, u_lin = lin.sigma_prior, lin.u_prior
        e_own = list(lin[at['prior']])
        z0 = 0.0
        if ops is FLOAT_OPS:
            # One run: only the two table points either side of t have weight; the
            # others' terms are exact zeros, so the sum is the same bit for bit.
            j0 = max(0, min(int(math.floor(t)), M - 2))
            table = (j0, j0 + 1)
        else:
            table = range(M)
        for j in table:
            w = ops.clip(1.0 - ops.abs(t - j), 0.0, 1.0)
            s = s + w * gain_sigma[j]
            u_lin = u_lin + w * gain_u[j]
            z0 = z0 + w * self._noise_ratio[j]
            for i in range(m):
                e_own[i] = e_own[i] + w * gain_nu[j * m + i]
        bl = self.boundary_layer
        switch = ops.sign(s) if bl == 0.0 else ops.clip(s / bl, -1.0, 1.0)
        u = u_lin - self.switching_gain * switch
        # The statistics of the schedule (module docstring), then t(k + 1).
        a, nu0, nu1, d_hat = self.adapt_pole, lin.nu0, lin.nu1, e_own[self.n]
        # The noise-only variance of d_hat expected from the innovations seen, averaged
        # like d_var itself (z0 of the gain in use: an unsmoothed z0(t) would make t
        # flip between the table's ends from one sample to the next).
        noise_var = a * memory.noise_var + (1.0 - a) * z0 * (nu0 * nu0 + nu1 * nu1)
        d_mean = a * memory.d_mean + (1.0 - a) * d_hat
        dev = d_hat - d_mean
        d_var = a * memory.d_var + (1.0 - a) * dev * dev
        # A floor at 1e-4 of the design's noise-only variance: without output noise both
        # moments decay to rounding and their ratio would be rounding too.
        z = d_var / (noise_var + self.variance_floor)
        c = (M - 1) / 2.0
        swing = self.authority * c * (z - self.snr_half) / (z + self.snr_half)
        t_next = c + ops.where(swing > 0.0, self.authority_up * swing, swing)
        return u, (e_own, noise_var, d_mean, d_var, t_next)

    def advance(self, lin, memory, pending, demanded, applied, ops):
        """Keep the base filter's state, the applied u(k), the own filter and the schedule."""
        if not self.adapting:
            return memory
        e_own, noise_var, d_mean, d_var, t_next = pending
        return (*self.block(lin, 'e_base'), applied, *e_own, noise_var, d_mean, d_var, t_next)


def noise_ratio(design, n: int, measurement_var_deg2: float) -> float:
    """z0: steady variance of d_hat under white output noise alone, per unit of trace(S).

    The filter's estimation error under noise only (the model right, d constant) obeys
    e(k) = (I - L C) A e(k-1) - L v(k), Cov v = R I; its steady covariance is the
    solution of the discrete Lyapunov equation, and [n, n] is the part d_hat shows.
    """
    from scipy.linalg import solve_discrete_lyapunov
    L = design.gain
    F = (np.eye(design.size) - L @ design.C) @ design.A
    sigma = solve_discrete_lyapunov(F, measurement_var_deg2 * L @ L.T)
    return float(sigma[n, n] / np.trace(design.innovation_covariance))

"""MR-SMC with the Kalman filter's matched-disturbance estimate in the control.

The paper's model-reference DSMC (Section IV, :mod:`~p15035_autopilot.laws.mrsmc`) is
fast: its switching vector S places the sliding poles and its reaching law
sigma(k+1) = phi_r sigma(k) pulls the state onto the reference trajectory w(k) within a
few samples, so a disturbance that moves (a sine of 5-15 s period, a gust, turbulence)
is rejected by feedback before an estimate of it could catch up. But (35) has no
integral action: a constant matched disturbance d leaves sigma = S b d / (1 - phi_r)
and a roll offset (MR-SMC's 87-89 % on a constant 0.2-0.8 deg disturbance, where the
laws with the Kalman estimate reach 100 %). ``dsmc-kf`` has the opposite profile. This
law keeps (35) and subtracts the estimate the augmented steady-state Kalman filter
already makes (:class:`~p15035_autopilot.control.estimators.SteadyStateKalman`: d, or d
and its change per sample when ``disturbance_rate_var_deg2`` > 0)::

    sigma(k)  = S (x_hat(k) - w(k))                                          (31)
    phi(k)    = phi_r (1 - beta |sigma(k)| / (|sigma(k)| + W))
    d_f(k)    = a d_f(k-1) + (1 - a) d_hat(k)
    u(k)      = u_35(k) - (phi_r - phi(k)) sigma(k) / (S b) - d_f(k)
    w(k+1)    = G w(k) + H r(k)                                               (20)

On the design model with x_hat = x, x(k+1) = A x + b (u + d):

    sigma(k+1) = phi(k) sigma(k) + S b (d(k) - d_f(k))

so the reaching law is a variable-rate one (``reaching_boost`` beta, ``reaching_width``
W) exactly when the estimate is right, and a constant d leaves no offset once d_hat has
converged (the filter is offset-free for a constant matched input). The disturbance
estimate acts on the low frequencies, the reaching law and the sliding poles on the
fast ones; the split between them is the filter's variances and the compensation
pole a (``compensation_pole``), tuned with the law's poles. Why a separate low-pass:
the filter's disturbance bandwidth sets two things at once, how fast d_hat follows d
and how well x_hat stays unbiased while d moves (with a slow disturbance state the
filter explains a moving d by a wrong state, and (35) then feeds back a wrong state).
With a > 0 the filter can keep a fast disturbance state (an unbiased x_hat for the
feedback) while the compensation -d_f acts as a slow integral only: a = 0 is the
compensation by d_hat itself, a -> 1 tends to MR-SMC (35) without compensation.

The variable rate is the discrete form of the exponential reaching law of Fallaha et
al. (IEEE TIE 58(2), 2011), whose gain grows with |s| (k / N(s), N = d0 + (1 - d0)
exp(-a |s|^p)), written with a rational instead of an exponential shape: near the
surface (|sigma| << W, output noise) the pole is phi_r and the loop is as quiet as
(34); far from it (a gust, turbulence, a step) the pole tends to phi_r (1 - beta) and
the state is pulled back faster. beta = 0 is the linear reaching law (34). Since
0 < phi(k) <= phi_r < 1, |sigma| contracts geometrically on the design model for any
beta in [0, 1) and any W > 0 (no chattering: the control is continuous in sigma).

Assumptions: the disturbance and the model mismatch are matched (in the range of b: on
this plant the gain and pole scalings are), and the reference model satisfies Theorem
1's matching conditions (21), as :class:`~p15035_autopilot.laws.mrsmc.MRSMC` checks. An
unmatched perturbation (a roll-rate gust) is rejected only through the surface and the
reaching law; w starts at the first state estimate after a reset (x0 = w0). With the
``true`` or ``reconstruct`` estimators there is no disturbance estimate (d_hat = 0) and
the law is MR-SMC (35) exactly.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from .mrsmc import design_reference_model, MRSMC, MRSMCParams
from ..model.declare import param
from ..model.surface import design_surface


@dataclass(frozen=True)
class MRKFParams(MRSMCParams):
    """Parameters of ``mrsmc-kf``: MR-SMC's and the variable reaching rate."""

    reaching_boost: float = param(0.0, low=0.0, high=1.0, high_open=True, tune=(0.0, 0.95),
                                  why='fraction beta by which the reaching pole shrinks far '
                                      'from the surface (0: the linear reaching law (34))')
    reaching_width: float = param(1.0, low=0.0, low_open=True, tune=(0.1, 10.0),
                                  tune_log=True,
                                  why='|sigma| W at which half the reaching boost acts, in '
                                      'units of the sliding variable')
    compensation_pole: float = param(0.0, low=0.0, high=1.0, high_open=True,
                                     tune=(0.0, 0.995),
                                     why='pole a of the low-pass between the disturbance '
                                         'estimate and the control (0: d_hat itself)')


@dataclass(frozen=True, eq=False)
class KalmanDisturbanceMRSMC(MRSMC):
    """MR-SMC control (35) minus the Kalman disturbance estimate (see the module docstring).

    Parameters are MR-SMC's and the variable reaching rate (:class:`MRKFParams`); the
    filter's variances (``process_var_deg2``, ``disturbance_var_deg2``,
    ``disturbance_rate_var_deg2``) are the estimator's, tuned with this law.

    Parameters
    ----------
    reaching_boost : float
        beta, 0 <= beta < 1.
    reaching_width : float
        W > 0, in units of sigma.
    compensation_pole : float
        a, 0 <= a < 1.
    """

    name: ClassVar[str] = 'mrsmc-kf'
    Params: ClassVar[type] = MRKFParams
    reads_disturbance: ClassVar[bool] = True
    tunes_estimator: ClassVar[bool] = True
    split_poles: ClassVar[bool] = True

    reaching_boost: float = 0.0
    reaching_width: float = 1.0
    compensation_pole: float = 0.0

    @classmethod
    def from_config(cls, config, model) -> 'KalmanDisturbanceMRSMC':
        """Build from an AutopilotConfig (``gains``, an :class:`MRKFParams`)."""
        p = config.gains
        reference = design_reference_model(model.A, model.b, model.C, p.reference_poles)
        S = design_surface(p.surface, model.A, model.b, p.sliding_poles)
        return cls(model.A, model.b, S, reference, p.phi_r,
                   reaching_boost=p.reaching_boost, reaching_width=p.reaching_width,
                   compensation_pole=p.compensation_pole)

    def __post_init__(self) -> None:
        if not (0.0 <= self.reaching_boost < 1.0 and self.reaching_width > 0.0
                and 0.0 <= self.compensation_pole < 1.0):
            raise ValueError('mrsmc-kf: 0 <= reaching_boost < 1, reaching_width > 0 and '
                             '0 <= compensation_pole < 1 failed')
        super().__post_init__()

    @property
    def outputs(self) -> tuple:
        """After sigma and the reference outputs: u_35, d_hat and w(k+1)."""
        return (('u', None), ('d_hat', None), ('w_next', self.n))

    @property
    def memory(self) -> tuple:
        """Return the memory blocks: the reference state w(k) and d_f(k-1)."""
        return (('w', self.n), ('d_filtered', None))

    def start(self, x_hat):
        """w(0) = x_hat(0), d_f = 0 (the filter's d_hat starts at 0 too)."""
        return (*x_hat[:self.n], 0.0)

    def linear(self, x, w, r):
        """MR-SMC's (31), (35), (20) on x_hat = x[:n] and w = memory[:n]; d_hat = x[n]."""
        sigma, phi_ref, psi_ref, u, w_next = super().linear(x[:self.n], w[:self.n], r)
        return sigma, phi_ref, psi_ref, u, x[self.n], w_next

    def control(self, lin, memory, r, ops):
        """Return u(k) of the module docstring; d_f(k) as pending."""
        s = lin.sigma
        a = ops.abs(s)
        boost = self.phi_r * self.reaching_boost * a / (a + self.reaching_width)
        pole = self.compensation_pole
        d_f = pole * memory.d_filtered + (1.0 - pole) * lin.d_hat
        return lin.u - boost * s / self.Sb - d_f, d_f

    def advance(self, lin, memory, pending, demanded, applied, ops):
        """w(k+1), open loop, and d_f(k)."""
        return (*self.block(lin, 'w_next'), pending)

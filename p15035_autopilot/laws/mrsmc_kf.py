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
    u(k)      = u_35(k) - d_hat(k)
    w(k+1)    = G w(k) + H r(k)                                               (20)

On the design model with x_hat = x, x(k+1) = A x + b (u + d):

    sigma(k+1) = phi_r sigma(k) + S b (d(k) - d_hat(k))

so the reaching law is (34) exactly when the estimate is right, and a constant d leaves
no offset once d_hat has converged (the filter is offset-free for a constant matched
input). The disturbance estimate acts on the low frequencies, the reaching law and the
sliding poles on the fast ones; the split between them is the filter's variances, tuned
with the law's poles.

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

from .mrsmc import MRSMC


@dataclass(frozen=True, eq=False)
class KalmanDisturbanceMRSMC(MRSMC):
    """MR-SMC control (35) minus the Kalman disturbance estimate (see the module docstring).

    Parameters are MR-SMC's (:class:`~p15035_autopilot.laws.mrsmc.MRSMCParams`); the
    filter's variances (``process_var_deg2``, ``disturbance_var_deg2``,
    ``disturbance_rate_var_deg2``) are the estimator's, tuned with this law.
    """

    name: ClassVar[str] = 'mrsmc-kf'
    reads_disturbance: ClassVar[bool] = True
    tunes_estimator: ClassVar[bool] = True
    split_poles: ClassVar[bool] = True

    def linear(self, x, w, r):
        """MR-SMC's (31), (35), (20) on x_hat = x[:n], the control minus d_hat = x[n]."""
        sigma, phi_ref, psi_ref, u, w_next = super().linear(x[:self.n], w, r)
        return sigma, phi_ref, psi_ref, u - x[self.n], w_next

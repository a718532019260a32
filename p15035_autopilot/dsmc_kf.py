"""DSMC with the Kalman filter's matched-disturbance estimate in the equivalent control.

Gao's DSMC (19) cancels what its model predicts; a matched disturbance d, and on this
plant every mismatch of the robust set (elevon effectiveness scales b = e1, pole scaling
changes only the first row of the companion-form A, both in the range of b), acts as
an input the law does not know, so s settles where the reaching law balances it:
0.75 deg of roll offset for d = 0.5 deg. ``dsmc-de`` estimates d from one sample of
the state estimate's increment, which differentiates the output noise (TV of dD 4.6 x
the PID's). This law takes the estimate the augmented steady-state Kalman filter already
makes (:class:`~p15035_autopilot.estimators.SteadyStateKalman`, the state d(k+1) = d(k)
with random-walk variance ``disturbance_var_deg2``: a filtered, offset-free estimate of
the lumped matched disturbance from the measured outputs themselves) and puts it into
the equivalent control, and replaces sgn(s) by a saturation of width ``boundary_layer``
(Slotine's boundary layer; sgn when 0):

    s(k) = c^T (x_hat(k) - x_ss(r))
    u(k) = u_gao,lin(k) - d_hat(k) - (eps tau / c^T b) sat(s(k) / boundary_layer)

With d_hat = d the disturbed reaching law is Gao's (17) again, inside the layer the
linear reaching law s(k+1) = (1 - q tau - eps tau / boundary_layer) s(k). The reaching
law and its conditions (eps > 0, 0 < q tau < 1) are Gao's; the sliding poles and the
estimator's disturbance bandwidth are the design's other parameters. With the ``true``
or ``reconstruct`` estimators there is no disturbance estimate (d_hat = 0) and the law
is Gao's with a boundary layer.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import ClassVar

from .dsmc import DSMC


@dataclass(frozen=True, eq=False)
class KalmanDisturbanceDSMC(DSMC):
    """Gao DSMC with the estimator's matched-disturbance estimate and a boundary layer.

    Parameters
    ----------
    boundary_layer : float
        Width of the saturation replacing sgn(s) [units of s]; 0 keeps sgn(s).
    """

    name: ClassVar[str] = 'dsmc-kf'
    reads_disturbance: ClassVar[bool] = True

    boundary_layer: float = 0.0

    @classmethod
    def from_config(cls, config, model) -> 'KalmanDisturbanceDSMC':
        """Build from an AutopilotConfig (Gao's fields and boundary_layer)."""
        gao = DSMC.from_config(config, model)
        return cls(gao.A, gao.b, gao.C, gao.c, gao.reaching,
                   boundary_layer=config.boundary_layer)

    def __post_init__(self) -> None:
        w = self.boundary_layer
        if not (isinstance(w, (int, float)) and math.isfinite(w) and w >= 0.0):
            raise ValueError(f'boundary_layer >= 0 failed (boundary_layer = {w!r})')
        super().__post_init__()

    def linear(self, x, memory, r):
        """Gao's linear part on x_hat = x[:n], minus the disturbance estimate d_hat = x[n]."""
        s, phi_ref, psi_ref, u = super().linear(x[:self.n], memory, r)
        return s, phi_ref, psi_ref, u - x[self.n]

    def control(self, lin, memory, r, ops):
        """Return the linear part minus (eps tau / c^T b) sat(s / boundary_layer)."""
        w = self.boundary_layer
        switch = ops.sign(lin[0]) if w == 0.0 else ops.clip(lin[0] / w, -1.0, 1.0)
        return lin[3] - self.switching_gain * switch, None

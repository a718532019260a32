"""DSMC with the Kalman filter's matched-disturbance estimate in the equivalent control.

Gao's DSMC (19) cancels what its model predicts; a matched disturbance d, and on this
plant every mismatch of the robust set (elevon effectiveness scales b = e1, pole scaling
changes only the first row of the companion-form A, both in the range of b), acts as
an input the law does not know, so s settles where the reaching law balances it:
0.75 deg of roll offset for d = 0.5 deg. ``dsmc-de`` estimates d from one sample of
the state estimate's increment, which differentiates the output noise (TV of dD 4.6 x
the PID's). This law takes the estimate the augmented steady-state Kalman filter already
makes (:class:`~p15035_autopilot.control.estimators.SteadyStateKalman`, the state d(k+1) = d(k)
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

from .dsmc import DSMC, GaoParams
from ..model.declare import param


@dataclass(frozen=True)
class KFParams(GaoParams):
    """Parameters of ``dsmc-kf``: Gao's and the boundary layer."""

    boundary_layer: float = param(0.0, low=0.0, tune=(0.0, 3.0),
                                  why='width of the saturation replacing sgn(s), in units of '
                                      'the sliding variable (0: sgn)')


@dataclass(frozen=True)
class HoldParams(KFParams):
    """Parameters of ``dsmc-hold``: dsmc-kf's and the capture/hold schedule."""

    capture_band_deg: float = param(0.3, unit='deg', low=0.0, low_open=True,
                                    why='estimated roll error below which samples count '
                                        'towards the hold mode')
    release_band_deg: float = param(1.0, unit='deg', low=0.0, low_open=True,
                                    why='estimated roll error beyond which the law returns '
                                        'to capture; > capture_band_deg')
    capture_time_s: float = param(1.0, unit='s', low=0.0,
                                  why='time inside capture_band_deg before hold (at least '
                                      'one sample)')
    hold_filter_pole: float = param(0.9, low=0.0, high=1.0, high_open=True,
                                    tune=(0.0, 0.98),
                                    why='disturbance-estimate low-pass pole in full hold')
    hold_gain: float = param(0.5, low=0.0, high=1.0, low_open=True, tune=(0.2, 1.0),
                             why='feedback scale in full hold (1: no change)')
    hold_ramp_s: float = param(2.0, unit='s', low=0.0,
                               why='time over which the hold reaches full strength (at '
                                   'least one sample)')

    def check_more(self) -> None:
        """release_band_deg > capture_band_deg."""
        if not self.release_band_deg > self.capture_band_deg:
            raise ValueError(f'release_band_deg > capture_band_deg failed '
                             f'({self.release_band_deg!r} <= {self.capture_band_deg!r})')


@dataclass(frozen=True, eq=False)
class KalmanDisturbanceDSMC(DSMC):
    """Gao DSMC with the estimator's matched-disturbance estimate and a boundary layer.

    Parameters
    ----------
    boundary_layer : float
        Width of the saturation replacing sgn(s) [units of s]; 0 keeps sgn(s).
    """

    name: ClassVar[str] = 'dsmc-kf'
    Params: ClassVar[type] = KFParams
    tunes_estimator: ClassVar[bool] = True
    split_poles: ClassVar[bool] = True
    reads_disturbance: ClassVar[bool] = True

    boundary_layer: float = 0.0

    @classmethod
    def from_config(cls, config, model) -> 'KalmanDisturbanceDSMC':
        """Build from an AutopilotConfig (Gao's parameters and the boundary layer)."""
        gao = DSMC.from_config(config, model)
        return cls(gao.A, gao.b, gao.C, gao.c, gao.reaching,
                   boundary_layer=config.gains.boundary_layer)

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
        s = lin.sigma
        switch = ops.sign(s) if w == 0.0 else ops.clip(s / w, -1.0, 1.0)
        return lin.u_linear - self.switching_gain * switch, None


@dataclass(frozen=True, eq=False)
class CaptureHoldDSMC(KalmanDisturbanceDSMC):
    """``dsmc-kf`` with a roll-capture and a roll-hold mode (a gain schedule on the error).

    In capture mode the law is ``dsmc-kf``. Once the estimated roll error
    |C_phi x_hat - r| has stayed below ``capture_band_deg`` for ``capture_samples`` samples
    in a row, the law holds: the disturbance estimate is low-pass filtered (pole up to
    ``hold_filter_pole``) and the feedback about the equilibrium is scaled (down to
    ``hold_gain``), both reached gradually over ``ramp_samples`` samples; an error beyond
    ``release_band_deg`` (a new reference, a gust) returns it to capture at once, and so
    does a persistent one: an error that has stayed at or beyond ``capture_band_deg`` for
    ``capture_samples`` samples in a row (a moving disturbance the held law follows too
    slowly; without this rule the law could sit in hold just inside the release band
    for good, as it did on a 0.5 deg sine of 30 s period). With
    n(k) the samples since hold began (0 in capture), rho(k) = min(1, n(k) / ramp_samples),
    a(k) = rho(k) ``hold_filter_pole`` and kappa(k) = 1 + rho(k) (``hold_gain`` - 1)::

        d_f(k) = a(k) d_f(k-1) + (1 - a(k)) d_hat(k)
        u(k)   = u_ss(r) + kappa(k) [u_gao,lin(k) - u_ss(r)
                                     - (eps tau / c^T b) sat(s(k) / boundary_layer)] - d_f(k)

    Why: the loop's noise bandwidth grows with the plant's effectiveness. A linear design
    fast enough to capture the weakest plant of a +-50 % gain range lets the strongest
    one follow its 0.2 deg output noise by ~0.15-0.2 deg; once captured only the noise is
    left to reject, and a lower gain with a slower disturbance estimate cuts that wander
    while the steady state (u = u_ss - d_hat, zero error) is unchanged. The ramp lets the
    slow modes still settling at capture finish at the capture speed (a full-strength
    hold at once makes them drift out of a tight band). The switch is bumpless: u is
    continuous in rho, and d_f starts from d_hat. ``hold_gain`` 1 with
    ``hold_filter_pole`` 0 is ``dsmc-kf`` exactly.

    Parameters
    ----------
    capture_band_deg : float
        Estimated roll error below which samples count towards hold [deg], > 0.
    release_band_deg : float
        Estimated roll error above which the law returns to capture [deg],
        > capture_band_deg.
    capture_samples : int
        Samples in a row inside ``capture_band_deg`` before hold, >= 1.
    ramp_samples : int
        Samples over which the hold mode reaches full strength, >= 1.
    hold_filter_pole : float
        Pole of the disturbance-estimate low-pass in full hold, 0 <= a < 1.
    hold_gain : float
        Feedback scale in full hold, 0 < kappa <= 1.
    """

    name: ClassVar[str] = 'dsmc-hold'
    Params: ClassVar[type] = HoldParams
    outputs: ClassVar[tuple] = (('u_linear', None), ('d_hat', None), ('u_ss', None),
                                ('roll_error', None))
    memory: ClassVar[tuple] = (('d_filtered', None), ('inside', None), ('hold', None),
                               ('held', None), ('outside', None))

    capture_band_deg: float = 0.3
    release_band_deg: float = 1.0
    capture_samples: int = 5
    ramp_samples: int = 10
    hold_filter_pole: float = 0.9
    hold_gain: float = 0.5

    @classmethod
    def from_config(cls, config, model) -> 'CaptureHoldDSMC':
        """Build from an AutopilotConfig (dsmc-kf's parameters and the hold schedule)."""
        kf = KalmanDisturbanceDSMC.from_config(config, model)
        p = config.gains
        samples = max(1, int(round(p.capture_time_s / config.tau_s)))
        ramp = max(1, int(round(p.hold_ramp_s / config.tau_s)))
        return cls(kf.A, kf.b, kf.C, kf.c, kf.reaching, boundary_layer=kf.boundary_layer,
                   capture_band_deg=p.capture_band_deg, release_band_deg=p.release_band_deg,
                   capture_samples=samples, ramp_samples=ramp,
                   hold_filter_pole=p.hold_filter_pole, hold_gain=p.hold_gain)

    def __post_init__(self) -> None:
        # The declarations (HoldParams) check the configured values; these are the
        # conditions on the law's own fields (in samples), for a law built directly.
        ok = (self.capture_band_deg > 0.0 and self.release_band_deg > self.capture_band_deg
              and self.capture_samples >= 1 and self.ramp_samples >= 1
              and 0.0 <= self.hold_filter_pole < 1.0 and 0.0 < self.hold_gain <= 1.0)
        if not ok:
            raise ValueError('dsmc-hold: 0 < capture band < release band, capture and ramp '
                             '>= 1 sample, 0 <= filter pole < 1, 0 < gain <= 1 failed')
        super().__post_init__()

    def linear(self, x, memory, r):
        """Gao's linear part, d_hat, u_ss(r) and the estimated roll error, as written."""
        s, phi_ref, psi_ref, u = DSMC.linear(self, x[:self.n], memory, r)
        u_ss = r / float(self.C[0] @ self.steady_state_gain)
        return s, phi_ref, psi_ref, u, x[self.n], u_ss, self.C[0] @ x[:self.n] - r

    def start(self, x_hat):
        """Capture, no samples counted, d_f = 0 (replaced by d_hat at once)."""
        return (0.0, 0.0, 0.0, 0.0, 0.0)

    def control(self, lin, memory, r, ops):
        """Mode from the error, then u(k) of the class docstring; the memory as pending."""
        err = ops.abs(lin.roll_error)
        inside = ops.where(err < self.capture_band_deg, memory.inside + 1.0, 0.0)
        outside = ops.where(err < self.capture_band_deg, 0.0, memory.outside + 1.0)
        release = ops.where(err > self.release_band_deg, 1.0,
                            ops.where(outside >= self.capture_samples, 1.0, 0.0))
        hold = ops.where(release > 0.5, 0.0,
                         ops.where(inside >= self.capture_samples, 1.0, memory.hold))
        held = hold * (memory.held + 1.0)
        rho = ops.clip(held / self.ramp_samples, 0.0, 1.0)
        a = self.hold_filter_pole * rho
        d_f = a * memory.d_filtered + (1.0 - a) * lin.d_hat
        kappa = 1.0 + (self.hold_gain - 1.0) * rho
        w, s = self.boundary_layer, lin.sigma
        switch = ops.sign(s) if w == 0.0 else ops.clip(s / w, -1.0, 1.0)
        u_ss = lin.u_ss
        u = u_ss + kappa * (lin.u_linear - u_ss - self.switching_gain * switch) - d_f
        return u, (d_f, inside, hold, held, outside)

    def advance(self, lin, memory, pending, demanded, applied, ops):
        """Keep d_f, the counts inside and outside the capture band, the mode, the hold."""
        return pending

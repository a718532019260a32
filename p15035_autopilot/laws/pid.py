"""PID roll loop in the style of ArduPilot's AP_RollController / PX4's FixedwingRollControl.

Structure (one sample k, tau = 0.2 s):

    rate_demand = clip((r - phi) / time_constant_s, +-max_rate_deg_s)     angle loop
    rate_error  = rate_demand - p
    I          += ki * rate_error * tau      (only if not pushing further into a limit)
    I           = clip(I, +-integrator_limit_deg)
    dD          = ff * rate_demand + kp * rate_error + I + kd * d(rate_error)/dt

The paper's model has no rate output, so the roll rate p is derived from the state
estimate: p(k) = (phi_hat(k) - phi_hat(k-1|k)) / tau, where both rolls are read from the
same estimate x_hat(k): phi_hat(k) = C_phi x_hat(k) and
phi_hat(k-1|k) = C_phi A^-1 (x_hat(k) - b u(k-1)) (on the shift-register models x_hat(k)
already holds v(k-1), v(k-2), so this is C_phi applied to the shifted estimate and u(k-1)
drops out). It is the backward difference of the estimated roll, with no extra state.
The row C_phi A^-1 is computed as the solution w of A^T w = C_phi (least squares), so a
model with a pole at or near z = 0 gives a finite row as long as the previous roll is
determined by x_hat(k) (C_phi orthogonal to A's null space); otherwise the law is refused.

Anti-windup as PX4: the integrator is frozen in the direction of the last saturation
(the applied dD differed from the demanded one), and clamped to +-integrator_limit_deg.

Tuning (procedure run by ``tools/tune_baselines.py``, on the nominal printed model, the
default Kalman estimator, a 10 deg roll step, 300 samples, no noise or disturbance):

1. ff = 1 / (steady roll-rate gain of the plant) would cancel the rate loop's steady error;
   the printed model's phi/dD response is nearly an integrator with about 1.7 deg/s per
   deg, so ff is searched in 0.2..0.6.
2. Grid search over time_constant_s (0.4..1), kp (0.05..0.5), ki (0.1..1), ff (0.2..0.6)
   (kd = 0: a derivative of a 5 Hz rate estimate only amplifies noise) minimising ITAE
   subject to overshoot <= 10 %, max |dD| <= 10 deg (actuator budget), a 6 dB gain
   margin (the loop with the elevon effectiveness doubled still settles in the 2 % band,
   overshoot <= 35 %) and disturbance rejection (0.5 deg constant matched disturbance:
   steady error <= 0.02 deg).
3. Result (the defaults below): time constant 0.6 s, kp 0.1, ki 0.3, ff 0.4, kd 0:
   nominal 10 deg step settles (2 %) in 2.8 s, overshoot 2.2 %, rise 0.95 s,
   max |dD| 9.3 deg, ITAE 3.8 deg s^2; gain x2: 5.8 s, 31.8 %; gain x0.5: 13.0 s, 18.0 %;
   0.5 deg disturbance: 4.4 s, 8.4 %, no steady error.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
import math
from typing import ClassVar

import numpy as np

from .law import AffineLaw
from ..model.declare import Declared, param
from ..model.plant import steady_state_gain


@dataclass(frozen=True)
class PIDParams(Declared):
    """Parameters of the roll PID; defaults: the tuning procedure above."""

    pid_time_constant_s: float = param(0.6, unit='s', low=0.0, low_open=True,
                                       tune=(0.2, 2.0),
                                       why='roll-angle loop time constant (ROLL_TCONST)')
    pid_kp_s: float = param(0.1, unit='s', low=0.0, tune=(0.01, 0.6), was=('pid_kp',),
                            why='rate P gain [deg dD per deg/s]')
    pid_ki: float = param(0.3, low=0.0, tune=(0.0, 1.5),
                          why='rate I gain [deg dD per deg of integrated rate error]')
    pid_kd_s2: float = param(0.0, unit='s^2', low=0.0, was=('pid_kd',),
                             why='rate D gain [deg dD per deg/s^2] (0: a 5 Hz rate derivative '
                                 'amplifies noise)')
    pid_ff_s: float = param(0.4, unit='s', low=0.0, tune=(0.0, 1.0), was=('pid_ff',),
                            why='rate feed-forward [deg dD per deg/s of rate demand]')
    pid_integrator_limit_deg: float = param(5.0, unit='deg', low=0.0, low_open=True,
                                            why='integrator clamp (IMAX), deg of dD')
    pid_max_rate_deg_s: float = param(60.0, unit='deg/s', low=0.0, low_open=True,
                                      why='roll-rate demand limit (RLL_RATE_MAX)')


@dataclass(frozen=True, eq=False)
class PIDRoll(AffineLaw):
    """ArduPilot/PX4-style roll PID on the elevon difference dD [deg].

    Parameters
    ----------
    A, b, C : ndarray
        Design model (for the roll-rate estimate and the reference outputs).
    tau_s : float
        Sample period [s].
    time_constant_s : float
        Angle-loop time constant (ArduPilot ROLL_TCONST, PX4 FW_R_TC) [s].
    kp : float
        Rate P gain [deg dD per deg/s].
    ki : float
        Rate I gain [deg dD per deg of integrated rate error].
    kd : float
        Rate D gain [deg dD per deg/s^2].
    ff : float
        Rate feed-forward [deg dD per deg/s of rate demand].
    integrator_limit_deg : float
        Integrator clamp (ArduPilot IMAX) [deg of dD].
    max_rate_deg_s : float
        Rate-demand limit (ArduPilot RLL_RATE_MAX) [deg/s].
    """

    name: ClassVar[str] = 'pid'
    Params: ClassVar[type] = PIDParams
    sliding: ClassVar[bool] = False
    outputs: ClassVar[tuple] = (('phi', None), ('rate', None))
    memory: ClassVar[tuple] = (('integrator', None), ('u_prev', None), ('err_prev', None),
                               ('sat_dir', None), ('started', None))

    A: np.ndarray
    b: np.ndarray
    C: np.ndarray
    tau_s: float
    gains: PIDParams = PIDParams()

    @classmethod
    def from_config(cls, config, model) -> 'PIDRoll':
        """Build from an AutopilotConfig (tau_s and ``gains``, a :class:`PIDParams`)."""
        return cls(model.A, model.b, model.C, config.tau_s, config.gains)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.tau_s) and self.tau_s > 0):
            raise ValueError(f'0 < tau_s < inf failed (tau_s = {self.tau_s})')
        self.rows      # derive now: a design that cannot be built fails here

    @cached_property
    def steady_state_gain(self) -> np.ndarray:
        """Return g = (I - A)^-1 b, the equilibrium state per unit of constant dD."""
        return steady_state_gain(self.A, self.b)

    @cached_property
    def previous_roll_row(self) -> np.ndarray:
        """Return w = C_phi A^-1 (solving A^T w = C_phi): phi(k-1) = w (x(k) - b u(k-1))."""
        A, c_phi = np.asarray(self.A, dtype=float), np.asarray(self.C, dtype=float)[0]
        w = np.linalg.lstsq(A.T, c_phi, rcond=None)[0]
        miss = float(np.max(np.abs(A.T @ w - c_phi)))
        if not miss <= 1e-9 * max(1.0, float(np.max(np.abs(c_phi)))):
            raise ValueError('pid: the previous roll is not determined by the state (C_phi A^-1 '
                             f'does not exist: residual {miss:.3g}); the rate needs it')
        return w

    def linear(self, x, memory, r):
        """Roll error, reference outputs, roll and its backward difference from x_hat(k).

        phi(k-1|k) = C_phi A^-1 (x_hat(k) - b u(k-1)): the previous roll read from the
        same estimate, so the rate is the backward difference of the estimated roll.
        """
        c_phi = self.C[0]
        u_prev = memory[self.memory_names.index('u_prev')]
        phi = c_phi @ x
        phi_prev = self.previous_roll_row @ (x - self.b * u_prev)
        rate = (phi - phi_prev) / self.tau_s
        g = self.steady_state_gain
        phi_ref, psi_ref = self.C @ (g * (r / float(c_phi @ g)))
        return phi - r, phi_ref, psi_ref, phi, rate

    def control(self, lin, memory, r, ops):
        """Angle loop, rate loop P/I/D + FF, integrator frozen into a limit and clamped."""
        g, tau = self.gains, self.tau_s
        lim, ilim = g.pid_max_rate_deg_s, g.pid_integrator_limit_deg
        rate_dem = ops.clip((r - lin.phi) / g.pid_time_constant_s, -lim, lim)
        err = rate_dem - lin.rate
        d_int = g.pid_ki * err * tau
        integrator = ops.where(memory.sat_dir * d_int > 0, memory.integrator,
                               ops.clip(memory.integrator + d_int, -ilim, ilim))
        # no derivative on the first sample
        deriv = memory.started * (err - memory.err_prev) / tau
        u = g.pid_ff_s * rate_dem + g.pid_kp_s * err + integrator + g.pid_kd_s2 * deriv
        return u, (integrator, err)

    def advance(self, lin, memory, pending, demanded, applied, ops):
        """Record the saturation direction and u(k-1) for the rate."""
        integrator, err = pending
        diff = demanded - applied
        sat_dir = ops.where(ops.abs(diff) <= 1e-12, 0.0, ops.sign(diff))
        return integrator, applied, err, sat_dir, 1.0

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

Anti-windup as PX4: the integrator is frozen in the direction of the last saturation
(the applied dD differed from the demanded one), and clamped to +-integrator_limit_deg.

Tuning (procedure run by ``bench/tune_baselines.py``, on the nominal printed model, the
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

from dataclasses import dataclass, field
import math

import numpy as np

# Result of the tuning procedure above (see bench/tune_baselines.py).
PID_TIME_CONSTANT_S = 0.6
PID_KP = 0.1
PID_KI = 0.3
PID_KD = 0.0
PID_FF = 0.4
PID_INTEGRATOR_LIMIT_DEG = 5.0
PID_MAX_RATE_DEG_S = 60.0


@dataclass
class PIDRoll:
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

    A: np.ndarray
    b: np.ndarray
    C: np.ndarray
    tau_s: float
    time_constant_s: float = PID_TIME_CONSTANT_S
    kp: float = PID_KP
    ki: float = PID_KI
    kd: float = PID_KD
    ff: float = PID_FF
    integrator_limit_deg: float = PID_INTEGRATOR_LIMIT_DEG
    max_rate_deg_s: float = PID_MAX_RATE_DEG_S
    sigma: float = field(init=False, default=0.0)

    def __post_init__(self) -> None:
        for name in ('tau_s', 'time_constant_s', 'integrator_limit_deg', 'max_rate_deg_s'):
            v = getattr(self, name)
            if not v > 0:
                raise ValueError(f'{name} > 0 failed ({name} = {v})')
        for name in ('kp', 'ki', 'kd', 'ff'):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f'pid {name} >= 0 failed ({name} = {v})')
        A = np.asarray(self.A, dtype=float)
        if A.shape != (4, 4):
            raise ValueError(f'the PID is written for the 4-state model, got A{A.shape}')
        self.c_phi = np.asarray(self.C, dtype=float)[0]
        # phi(k-1) = w x(k) - g u(k-1)
        self.w_prev = self.c_phi @ np.linalg.inv(A)
        self.g_prev = float(self.w_prev @ np.asarray(self.b, dtype=float))
        self._ss_gain = np.linalg.solve(np.eye(A.shape[0]) - A, self.b)
        self._ss_phi = float(self.c_phi @ self._ss_gain)
        # Fixed rows, evaluated in floats: phi = C_phi x and
        # p = (phi(k) - phi(k-1)) / tau = ((C_phi - w)^T x + g u(k-1)) / tau.
        self._phi_x = tuple(self.c_phi.tolist())
        self._rate_x = tuple(((self.c_phi - self.w_prev) / self.tau_s).tolist())
        self._rate_u = self.g_prev / self.tau_s
        self._ref_r = tuple((np.asarray(self.C) @ self._ss_gain / self._ss_phi).tolist())
        self.reset()

    def reset(self) -> None:
        """Zero the integrator and the rate history."""
        self.integrator = 0.0
        self.sigma = 0.0
        self.reference_outputs = (0.0, 0.0)     # (phi, psi) of x_ss(r) [deg]
        self._u_prev = 0.0
        self._err_prev: float | None = None
        self._demanded = 0.0
        self._sat_dir = 0.0

    def roll_rate(self, x) -> float:
        """Estimated roll rate p(k) [deg/s] from the estimate x_hat(k) (4 floats)."""
        x0, x1, x2, x3 = x
        k0, k1, k2, k3 = self._rate_x
        return k0 * x0 + k1 * x1 + k2 * x2 + k3 * x3 + self._rate_u * self._u_prev

    def command(self, x, roll_ref_deg: float = 0.0) -> float:
        """Demanded dD [deg] for the estimate x (4 floats) at this step."""
        x0, x1, x2, x3 = x
        r = roll_ref_deg
        c0, c1, c2, c3 = self._phi_x
        phi = c0 * x0 + c1 * x1 + c2 * x2 + c3 * x3
        k0, k1, k2, k3 = self._rate_x          # rate = roll_rate(x), written out
        rate = k0 * x0 + k1 * x1 + k2 * x2 + k3 * x3 + self._rate_u * self._u_prev
        self.sigma = phi - r
        phi_r, psi_r = self._ref_r
        self.reference_outputs = (phi_r * r, psi_r * r)
        lim = self.max_rate_deg_s
        rate_dem = (r - phi) / self.time_constant_s
        rate_dem = -lim if rate_dem < -lim else (lim if rate_dem > lim else rate_dem)
        err = rate_dem - rate
        d_int = self.ki * err * self.tau_s
        if not self._sat_dir * d_int > 0:
            ilim = self.integrator_limit_deg
            i = self.integrator + d_int
            self.integrator = -ilim if i < -ilim else (ilim if i > ilim else i)
        deriv = 0.0 if self._err_prev is None else (err - self._err_prev) / self.tau_s
        self._err_prev = err
        self._demanded = self.ff * rate_dem + self.kp * err + self.integrator + self.kd * deriv
        return self._demanded

    def applied(self, x, u_applied: float) -> None:
        """Record the post-limit dD: saturation direction and u(k-1) for the rate."""
        diff = self._demanded - u_applied
        self._sat_dir = 0.0 if abs(diff) <= 1e-12 else math.copysign(1.0, diff)
        self._u_prev = float(u_applied)

"""Longitudinal hold: altitude and airspeed, so that the lateral law is what is tested.

Runs at the FDM rate inside the simulator (the lateral controller runs at 5 Hz):

    theta_cmd = theta_trim + kp_h e_h + ki_h int e_h dt,     e_h = h_ref - h  [m]
                (clipped to +-max_pitch_cmd_deg about trim; integrator frozen there)
    dA        = dA_trim - kp_theta (theta_cmd - theta) + kq q                   [deg]
    throttle  = thr_trim + kp_v e_v + ki_v int e_v dt,       e_v = V_ref - V   [m/s]

Positive dA (both trailing edges down) pitches nose down, hence the signs. dA is the
elevon average; the lateral dD is added by the mixer dL = dA + dD/2, dR = dA - dD/2.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from .jsbsim_plant import Trim


@dataclass
class LongitudinalHold:
    """Pitch/altitude and airspeed PID on dA [deg] and throttle (see the module notes).

    Parameters
    ----------
    trim : Trim
        Operating point (references and feed-forward terms).
    dt_s : float
        Update period (the FDM step) [s].
    kp_h_deg_per_m, ki_h_deg_per_m_s : float
        Altitude loop gains [deg of pitch per m, per m s].
    max_pitch_cmd_deg : float
        Pitch command authority about trim [deg].
    kp_theta : float
        Pitch loop gain [deg dA per deg].
    kq_deg_per_deg_s : float
        Pitch-rate damping [deg dA per deg/s].
    kp_v_per_m_s, ki_v_per_m : float
        Airspeed loop gains [throttle per m/s, per m].
    """

    trim: Trim
    dt_s: float
    kp_h_deg_per_m: float = 1.0
    ki_h_deg_per_m_s: float = 0.1
    max_pitch_cmd_deg: float = 15.0
    kp_theta: float = 0.8
    kq_deg_per_deg_s: float = 0.05
    kp_v_per_m_s: float = 0.1
    ki_v_per_m: float = 0.05
    _ih: float = field(default=0.0, init=False)
    _iv: float = field(default=0.0, init=False)

    def __post_init__(self) -> None:
        for name in ('dt_s', 'max_pitch_cmd_deg'):
            if not getattr(self, name) > 0:
                raise ValueError(f'{name} > 0 failed ({name} = {getattr(self, name)})')

    def update(self, theta_deg: float, q_deg_s: float, airspeed_m_s: float,
               altitude_m: float) -> tuple[float, float]:
        """Return (dA [deg], throttle 0..1) for pitch [deg], pitch rate [deg/s], V, h [m]."""
        tr = self.trim
        e_h = tr.altitude_m - altitude_m
        lim = self.max_pitch_cmd_deg
        dtheta = self.kp_h_deg_per_m * e_h + self.ki_h_deg_per_m_s * self._ih
        if -lim < dtheta < lim:
            self._ih += e_h * self.dt_s
        # min(max(x, -lim), lim) and min(max(thr, 0), 1) written out: the same values.
        dtheta = -lim if dtheta < -lim else (lim if dtheta > lim else dtheta)
        theta_cmd = tr.alpha_deg + dtheta      # level trim: theta = alpha
        dA = tr.dA_deg - self.kp_theta * (theta_cmd - theta_deg) + \
            self.kq_deg_per_deg_s * q_deg_s
        e_v = tr.airspeed_m_s - airspeed_m_s
        thr = tr.throttle + self.kp_v_per_m_s * e_v + self.ki_v_per_m * self._iv
        if 0.0 < thr < 1.0:
            self._iv += e_v * self.dt_s
        return dA, (0.0 if thr < 0.0 else (1.0 if thr > 1.0 else thr))

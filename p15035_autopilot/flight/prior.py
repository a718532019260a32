"""A first-principles prior model of an aircraft's lateral axis, for its first flight.

Before any flight data exists the laws still need a design model (every law runs on a
model-based state estimate). This builds one in the paper's form from four numbers the
aircraft's ``p15035.yaml`` gives (each derived there from the aircraft's coefficients):

    servo:   d' = (dD - d) / T_servo                     (first-order elevon lag)
    roll:    p' = (K d - p) / T_roll                      (roll subsidence, K = p/dD steady)
    bank:    phi' = p - phi / T_spiral                    (spiral mode)
    heading: psi' = (g / V) phi - psi / T_leak            (turn rate of a banked aircraft)

discretised with a zero-order hold at tau_s and written in the shift-register form (5).
The heading leak (T_leak long) keeps (I - A) invertible, which the laws' set-point
formulas need; the lag T_servo of about 0.1 s stands for the servo and the attitude
estimate. (The pid law reads the previous roll through C_phi A^-1, see pid.py; with
T_servo = 0.02 s, a lag pole near z = 0, it fails on the prior: 33.5 deg rms on
square:15:20 on the X8 with dD at the elevon limits, against 0.91 deg with 0.1 s; 120 s,
no turbulence.) p15035 identify then replaces the prior with a fitted model. Like an
identified model, the prior's file carries the design of :mod:`p15035_autopilot.study.design`
(its PID gains scaled to the prior's roll-rate effectiveness fly the identification
flight).
"""

from __future__ import annotations

import numpy as np

from ..model.plant import LateralModel
from ..model.plant import shift_register

G_M_S2 = 9.80665


def prior_model(prior: dict, airspeed_m_s: float, tau_s: float = 0.2,
                name: str = 'prior') -> LateralModel:
    """Build the prior (see the module notes) from the aircraft's ``prior`` mapping.

    Parameters
    ----------
    prior : dict
        ``roll_rate_gain_deg_s_per_deg`` (K), ``roll_time_constant_s``,
        ``spiral_time_constant_s``, ``servo_time_constant_s``, ``heading_leak_s``.
    airspeed_m_s : float
        Trim airspeed [m/s] (turn-rate gain g/V).
    tau_s : float
        Sample period [s].
    name : str
        Model name.
    """
    try:
        K = float(prior['roll_rate_gain_deg_s_per_deg'])
        Tr = float(prior['roll_time_constant_s'])
        Ts = float(prior['spiral_time_constant_s'])
        Tv = float(prior['servo_time_constant_s'])
        Tl = float(prior['heading_leak_s'])
    except (KeyError, TypeError, ValueError) as exc:
        raise ValueError(f'aircraft prior model: missing or bad entry ({exc})') from None
    if not all(v > 0 for v in (K, Tr, Ts, Tv, Tl, airspeed_m_s)):
        raise ValueError('aircraft prior model: every constant must be > 0')
    g_v = G_M_S2 / airspeed_m_s          # deg/s of heading per deg of bank
    A = np.array([[-1 / Tv, 0, 0, 0],
                  [K / Tr, -1 / Tr, 0, 0],
                  [0, 1, -1 / Ts, 0],
                  [0, 0, g_v, -1 / Tl]])
    B = np.array([[1 / Tv], [0], [0], [0]])
    C = np.array([[0, 0, 1, 0], [0, 0, 0, 1.0]])
    # Zero-order hold and the transfer functions, as scipy.signal's cont2discrete and
    # ss2tf compute them (without importing scipy.signal: 0.4 s of every flight).
    import scipy.linalg
    n = A.shape[0]
    em = np.zeros((n + 1, n + 1))
    em[:n, :n], em[:n, n:] = A, B
    ms = scipy.linalg.expm(tau_s * em)[:n]
    Ad, Bd = ms[:, :n], ms[:, n:]
    den = np.poly(Ad)
    num = np.array([np.poly(Ad - Bd @ C[k:k + 1]) + (0.0 - 1) * den for k in range(2)])
    num[:, 0] = 0.0                                   # D = 0 exactly (rounding)
    return shift_register(num, den, name, tau_s)

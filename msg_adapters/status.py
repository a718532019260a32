"""The controller's status message, p15035_msgs/LateralStatus, when the interfaces are built.

``make interfaces`` (run by ``make setup``) builds interfaces/p15035_msgs into the venv;
without it :data:`LateralStatus` is None, :data:`MISSING` says why, and the package runs
on its stamped standard types alone. Angles are radians on the topic (REP 103), degrees
in the core: converted here.
"""

from __future__ import annotations

import math

from .ros import ns_to_stamp

try:
    from p15035_msgs.msg import LateralStatus
    MISSING = ''
except ImportError as exc:  # not built (no cmake, or make interfaces not run)
    LateralStatus = None
    MISSING = f'p15035_msgs not importable ({exc}); run make interfaces'


def lateral_status(stamp_ns: int, law: str, mode: str, roll_reference_deg: float,
                   roll_deg: float, sigma: float, dD_deg: float, saturated: bool,
                   failsafe_reason: str, msg=None):
    """Fill a LateralStatus (``msg``, made here when None); angles given in degrees.

    Parameters
    ----------
    stamp_ns : int
        Stamp: the imu stamp the step answers [ns].
    law, mode : str
        Law name; mode: the failsafe state in lower case while active (``ok``,
        ``waiting``, ``hold``, ``neutral``), ``ramp`` while dD ramps to neutral after a
        deactivate.
    roll_reference_deg, roll_deg, dD_deg : float
        Roll reference, the roll the law was given, applied dD [deg] (NaN: none).
    sigma : float
        The law's sliding variable (roll error for pid and lqr; NaN: none).
    saturated : bool
        The command hit the surface limit.
    failsafe_reason : str
        Why the failsafe holds or neutralises ('' when it does not).
    msg : LateralStatus, optional
        One made by this function earlier, refilled in place.
    """
    if msg is None:
        msg = LateralStatus()
    ns_to_stamp(stamp_ns, msg.header.stamp)
    msg.law, msg.mode, msg.failsafe_reason = law, mode, failsafe_reason
    msg.roll_reference_rad = math.radians(roll_reference_deg)
    msg.roll_estimate_rad = math.radians(roll_deg)
    msg.sliding_variable = float(sigma)
    msg.elevon_difference_rad = math.radians(dD_deg)
    msg.saturated = bool(saturated)
    return msg

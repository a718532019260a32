"""Angle helpers of the control core (pure Python, no ROS).

Used by the heading loop and by the message adapters (which re-export them).
"""

from __future__ import annotations

import math


def wrap_pi(angle_rad: float) -> float:
    """Angle wrapped to [-pi, pi) [rad]."""
    return (angle_rad + math.pi) % (2 * math.pi) - math.pi


def wrap_180(angle_deg: float) -> float:
    """Angle wrapped to [-180, 180) [deg]."""
    return (angle_deg + 180.0) % 360.0 - 180.0


def unwrap_deg(previous_deg: float | None, new_deg: float) -> float:
    """``new_deg`` shifted by whole turns to lie within 180 deg of ``previous_deg``."""
    if previous_deg is None:
        return new_deg
    return previous_deg + wrap_180(new_deg - previous_deg)

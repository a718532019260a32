"""Heading outer loop: heading error to a bank-limited roll reference (no ROS).

With one input (dD) the aircraft cannot hold roll and yaw independently: the
steady-state map from dD to (phi, psi) has rank one, and psi has a
non-minimum-phase zero (z = 1.25) that no law may invert. Yaw is therefore
steered *through* roll: this loop turns the heading error into a roll reference
for the inner sliding-mode roll loop, limited to a bank angle.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from .angles import wrap_180


@dataclass
class HeadingLoop:
    """Proportional-integral heading loop with a bank limit and anti-windup.

    Parameters
    ----------
    gain : float
        Roll reference per heading error [deg/deg].
    integral_gain_per_s : float
        Integral gain [deg roll per deg heading error per s] (0 for none).
    bank_limit_deg : float
        Largest roll reference magnitude [deg].
    tau_s : float
        Sample period [s].
    """

    gain: float = 1.0
    integral_gain_per_s: float = 0.0
    bank_limit_deg: float = 20.0
    tau_s: float = 0.2
    integral_deg: float = 0.0

    def __post_init__(self) -> None:
        for name in ('gain', 'integral_gain_per_s', 'bank_limit_deg', 'tau_s'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f'{name} >= 0 failed ({name} = {value})')

    def reset(self) -> None:
        """Forget the integral."""
        self.integral_deg = 0.0

    def step(self, psi_ref_deg: float, psi_deg: float) -> float:
        """Roll reference [deg] for heading reference and heading [deg] (clockwise)."""
        error = wrap_180(psi_ref_deg - psi_deg)
        lim = self.bank_limit_deg
        unclamped = self.gain * error + self.integral_deg
        if abs(unclamped) < lim:
            # Integrate only while the output is not at the bank limit (anti-windup).
            self.integral_deg += self.integral_gain_per_s * self.tau_s * error
        return min(max(self.gain * error + self.integral_deg, -lim), lim)

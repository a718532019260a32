"""Elevon mixing (DESIGN section 3).

dA = (dL + dR)/2 is the average (pitch, held at trim here), dD = dL - dR the
difference, so dL = dA + dD/2 and dR = dA - dD/2. Positive deflection is trailing
edge down; positive dD rolls right (positive phi). Limits apply per surface after
mixing, and the dD that the surfaces really make is returned so the law and the
estimator see the applied input, not the demanded one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class ElevonCommand:
    """One mixed command [deg]."""

    left_deg: float
    right_deg: float
    demanded_dD_deg: float

    @property
    def dD_deg(self) -> float:
        """Applied elevon difference dL - dR."""
        return self.left_deg - self.right_deg

    @property
    def dA_deg(self) -> float:
        """Applied elevon average (dL + dR)/2."""
        return 0.5 * (self.left_deg + self.right_deg)

    @property
    def saturated(self) -> bool:
        """True when a limit changed the difference."""
        return abs(self.dD_deg - self.demanded_dD_deg) > 1e-12


@dataclass(frozen=True)
class ElevonMixer:
    """Mixer with symmetric per-surface limits.

    Parameters
    ----------
    limit_deg : float
        Deflection limit of each surface [deg]; ``math.inf`` for none.
    trim_deg : float
        Elevon average dA held for pitch trim [deg].
    """

    limit_deg: float = math.inf
    trim_deg: float = 0.0

    def __post_init__(self) -> None:
        if not self.limit_deg > 0:
            raise ValueError(f'limit_deg > 0 failed (limit_deg = {self.limit_deg})')
        if not (math.isfinite(self.trim_deg) and abs(self.trim_deg) < self.limit_deg):
            raise ValueError(f'|trim_deg| < limit_deg failed (trim_deg = {self.trim_deg})')

    def mix(self, dD_deg: float, dA_deg: float | None = None) -> ElevonCommand:
        """Left/right deflections for a difference dD (and average dA, trim by default)."""
        if not math.isfinite(dD_deg):
            raise ValueError(f'dD must be finite, got {dD_deg}')
        dA = self.trim_deg if dA_deg is None else dA_deg
        lim = self.limit_deg
        left = min(max(dA + 0.5 * dD_deg, -lim), lim)
        right = min(max(dA - 0.5 * dD_deg, -lim), lim)
        return ElevonCommand(left, right, dD_deg)

    def neutral(self) -> ElevonCommand:
        """Both surfaces at trim, dD = 0."""
        return ElevonCommand(self.trim_deg, self.trim_deg, 0.0)


def unmix(left_deg: float, right_deg: float) -> tuple[float, float]:
    """(dD, dA) from left and right deflections."""
    return left_deg - right_deg, 0.5 * (left_deg + right_deg)

"""Elevon mixing.

dA = (dL + dR)/2 is the average (pitch, held at trim here), dD = dL - dR the
difference, so dL = dA + dD/2 and dR = dA - dD/2. Positive deflection is trailing
edge down; positive dD rolls right (positive phi). Limits apply per surface after
mixing, and the dD that the surfaces really make is returned so the law and the
estimator see the applied input, not the demanded one.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from ..model.declare import Declared, param


class ElevonCommand:
    """One mixed command [deg] (immutable).

    A plain class with ``__slots__`` and read-only properties rather than a frozen
    dataclass: one is built every controller step, and a frozen dataclass's
    ``__init__`` (``object.__setattr__`` per field) costs more than the rest of the mixer.

    Parameters
    ----------
    left_deg, right_deg : float
        Applied left and right deflections dL, dR [deg].
    demanded_dD_deg : float
        Elevon difference the law asked for, before the limits [deg].
    """

    __slots__ = ('_left', '_right', '_demanded')

    def __init__(self, left_deg: float, right_deg: float, demanded_dD_deg: float):
        self._left = left_deg
        self._right = right_deg
        self._demanded = demanded_dD_deg

    @property
    def left_deg(self) -> float:
        """Return the applied left deflection dL [deg]."""
        return self._left

    @property
    def right_deg(self) -> float:
        """Return the applied right deflection dR [deg]."""
        return self._right

    @property
    def demanded_dD_deg(self) -> float:
        """Return the demanded elevon difference, before the limits [deg]."""
        return self._demanded

    @property
    def dD_deg(self) -> float:
        """Return the applied elevon difference dL - dR."""
        return self._left - self._right

    @property
    def dA_deg(self) -> float:
        """Return the applied elevon average (dL + dR)/2."""
        return 0.5 * (self._left + self._right)

    @property
    def saturated(self) -> bool:
        """Return True when a limit changed the difference."""
        return abs(self.dD_deg - self._demanded) > 1e-12

    def _key(self) -> tuple[float, float, float]:
        return (self._left, self._right, self._demanded)

    def __eq__(self, other: object) -> bool:
        if other.__class__ is not self.__class__:
            return NotImplemented
        return self._key() == other._key()

    def __hash__(self) -> int:
        return hash(self._key())

    def __repr__(self) -> str:
        return (f'ElevonCommand(left_deg={self._left!r}, right_deg={self._right!r}, '
                f'demanded_dD_deg={self._demanded!r})')


def clamp(v: float, lim: float) -> float:
    """Return min(max(v, -lim), lim): one surface's travel limit (a float)."""
    # Written out: the builtins cost more than the rest of a mix.
    return -lim if v < -lim else (lim if v > lim else v)


def clamp_rows(v, lim: float, out):
    """Return :func:`clamp` of every element of the array ``v``, written into ``out``."""
    import numpy as np
    np.maximum(v, -lim, out=out)
    np.minimum(out, lim, out=out)
    return out


@dataclass(frozen=True)
class MixerParams(Declared):
    """What the mixer needs: the surface limit and the pitch trim."""

    elevon_limit_deg: float = param(math.inf, unit='deg', low=0.0, low_open=True,
                                    was=('limit_deg',),
                                    why='per-surface deflection limit (inf: none)')
    trim_deg: float = param(0.0, unit='deg',
                            why='elevon average dA held for pitch trim; |trim| < the limit')

    def check_more(self) -> None:
        """|trim_deg| < elevon_limit_deg (through the mixer's own check)."""
        ElevonMixer(self.elevon_limit_deg, self.trim_deg)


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
        return ElevonCommand(clamp(dA + 0.5 * dD_deg, lim), clamp(dA - 0.5 * dD_deg, lim),
                             dD_deg)

    def neutral(self) -> ElevonCommand:
        """Both surfaces at trim, dD = 0."""
        return ElevonCommand(self.trim_deg, self.trim_deg, 0.0)


def unmix(left_deg: float, right_deg: float) -> tuple[float, float]:
    """(dD, dA) from left and right deflections."""
    return left_deg - right_deg, 0.5 * (left_deg + right_deg)

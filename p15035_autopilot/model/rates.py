"""Loop rates: the paper's 5 Hz design values carried to any sample period by z = exp(sT).

The paper states its poles in discrete time at tau = 0.2 s (sliding poles 0.5, reference
poles 0.6, ...). A pole z5 at 5 Hz is the continuous-time pole s = ln(z5) / 0.2 s; at a
sample period T the same continuous pole is z = exp(s T) = z5 ** (T / 0.2 s). At
T = 0.2 s the exponent is exactly 1, so every 5 Hz number is reproduced bit for bit.
Per-sample noise variances of a continuous white process scale with T (Q_d = Q_c T).
"""

from __future__ import annotations

import cmath
import math

PAPER_TAU_S = 0.2
"""The paper's sample period [s] (5 Hz): the period its discrete design values hold at."""

MIN_RATE_HZ = 5.0
MAX_RATE_HZ = 100.0
"""The loop rates the package is designed and tested for [Hz]."""


def map_pole(z, tau_s: float, from_tau_s: float = PAPER_TAU_S):
    """Map a discrete pole at ``from_tau_s`` to the same continuous pole at ``tau_s``.

    Parameters
    ----------
    z : float or complex
        Pole at sample period ``from_tau_s`` (a real pole in [0, 1) stays real).
    tau_s, from_tau_s : float
        Sample periods [s].

    Returns
    -------
    float or complex
        ``exp(ln(z) tau_s / from_tau_s)``; exactly ``z`` when the periods are equal,
        0 for z = 0 (a deadbeat pole stays deadbeat).
    """
    ratio = tau_s / from_tau_s
    if ratio == 1.0:
        return z
    if isinstance(z, complex) and z.imag != 0.0:
        return cmath.exp(cmath.log(z) * ratio)
    z = float(z.real if isinstance(z, complex) else z)
    if z == 0.0:
        return 0.0
    if z < 0.0:
        return cmath.exp(cmath.log(complex(z)) * ratio)
    return z ** ratio


def scale_variance(var_per_sample: float, tau_s: float,
                   from_tau_s: float = PAPER_TAU_S) -> float:
    """Per-sample variance of a continuous white process at ``tau_s`` (Q_d = Q_c T)."""
    ratio = tau_s / from_tau_s
    return var_per_sample if ratio == 1.0 else var_per_sample * ratio


def check_rate(rate_hz: float) -> float:
    """Return the sample period [s] of ``rate_hz``; ValueError outside 5-100 Hz."""
    if not (math.isfinite(rate_hz) and MIN_RATE_HZ <= rate_hz <= MAX_RATE_HZ):
        raise ValueError(f'rate_hz must be in {MIN_RATE_HZ:g}..{MAX_RATE_HZ:g} Hz '
                         f'(got {rate_hz:g})')
    return 1.0 / rate_hz

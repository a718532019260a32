"""Disengage ramp: the commands that bring dD from its last value to neutral.

When the controller stops commanding (lifecycle deactivate, ``~/engage`` false) the
surfaces must not jump: a jump of dD is a roll-rate kick at the worst moment. The
controller publishes these commands, one per sample, then nothing.
"""

from __future__ import annotations

import math

from .mixer import ElevonCommand, ElevonMixer


def ramp_samples(ramp_s: float, tau_s: float) -> int:
    """Return the samples of a ramp lasting at most ``ramp_s`` [s] at period ``tau_s`` [s].

    At least one: the last command of every ramp is neutral.
    """
    if not (math.isfinite(ramp_s) and ramp_s >= 0):
        raise ValueError(f'ramp_s >= 0 failed (ramp_s = {ramp_s})')
    if not (math.isfinite(tau_s) and tau_s > 0):
        raise ValueError(f'tau_s > 0 failed (tau_s = {tau_s})')
    return max(1, math.floor(ramp_s / tau_s + 1e-9))


def neutral_ramp(mixer: ElevonMixer, from_dD_deg: float, ramp_s: float,
                 tau_s: float) -> tuple[ElevonCommand, ...]:
    """Commands ramping dD linearly from ``from_dD_deg`` [deg] to 0 within ``ramp_s`` [s].

    Parameters
    ----------
    mixer : ElevonMixer
        The law's mixer (limits, trim: dA stays at trim throughout).
    from_dD_deg : float
        The last dD commanded [deg]; a non-finite value ramps from 0 (neutral at once).
    ramp_s : float
        Longest ramp [s]; the n = max(1, floor(ramp_s / tau_s)) commands take n * tau_s.
    tau_s : float
        Sample period [s].

    Returns
    -------
    tuple of ElevonCommand
        n commands, dD_i = from_dD_deg * (1 - i / n) for i = 1..n; the last is
        ``mixer.neutral()``.
    """
    n = ramp_samples(ramp_s, tau_s)
    start = from_dD_deg if math.isfinite(from_dD_deg) else 0.0
    return tuple(mixer.mix(start * (1.0 - i / n)) for i in range(1, n)) + (mixer.neutral(),)

"""Per-run metrics after settling and after disturbance events, vectorised over runs.

With e = r - phi (true roll), t the sample times [s], ``settle_s`` the settling window
and ``bands_deg`` the success bands (``b``):

=========================  ==========================================================
metric                     definition
=========================  ==========================================================
rms_after_settling_deg     sqrt(mean e^2) over t >= settle_s
peak_after_settling_deg    max |e| over t >= settle_s
recovery_time_s            per event at t_e (a step, ramp or gust start, a fault's
                           onset): time from t_e to the end of the last sample at or
                           after t_e with |e| > the first band (0 if none, inf if the
                           last sample is outside); the largest over the run's events
                           (nan for a run without events)
total_variation_deg        sum |dD(k+1) - dD(k)| (dD the mixer's applied difference)
peak_abs_dD_deg            max |dD|
saturation_time_s          tau x samples whose applied dD differs from the demanded one
bounded                    every sample finite and max |phi| <= max_abs_roll_deg
success_<b>deg             bounded and peak_after_settling_deg <= b (one per band)
=========================  ==========================================================
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

SATURATION_TOL_DEG = 1e-12
CONTINUOUS = ('rms_after_settling_deg', 'peak_after_settling_deg', 'recovery_time_s',
              'total_variation_deg', 'peak_abs_dD_deg', 'saturation_time_s')
"""The continuous metrics, in report order (every one lower-is-better)."""


def success_key(band_deg: float) -> str:
    """Return the name of the success flag at a band, e.g. ``success_0.5deg``."""
    return f'success_{band_deg:g}deg'


def event_metrics(t, phi, roll_command, dD, dD_demanded, tau_s: float, *, settle_s: float,
                  bands_deg: Sequence[float] = (0.5, 1.0),
                  events: Sequence[Sequence[float]] | None = None,
                  max_abs_roll_deg: float = 90.0) -> dict[str, np.ndarray]:
    """Every metric of the module docstring, one value per run.

    Parameters
    ----------
    t : ndarray, shape (steps,)
        Sample times [s].
    phi, dD, dD_demanded : ndarray, shape (runs, steps)
        True roll, applied and demanded elevon difference [deg].
    roll_command : ndarray, shape (steps,) or (runs, steps)
        Roll command [deg].
    tau_s : float
        Sample period [s].
    settle_s : float
        Start of the window the after-settling metrics and success look at [s].
    bands_deg : sequence of float
        Success bands [deg]; the first one also defines recovery.
    events : sequence of sequences of float, optional
        Event times of each run [s] (None: no run has events).
    max_abs_roll_deg : float
        Bound beyond which a run counts as diverged [deg].
    """
    t = np.asarray(t, dtype=float)
    y = np.atleast_2d(np.asarray(phi, dtype=float))
    dD = np.atleast_2d(np.asarray(dD, dtype=float))
    dD_demanded = np.atleast_2d(np.asarray(dD_demanded, dtype=float))
    runs, steps = y.shape
    r = np.broadcast_to(np.asarray(roll_command, dtype=float), y.shape)
    after = t >= settle_s
    if not after.any():
        raise ValueError(f'settle_s {settle_s} s is beyond the run ({t[-1]} s)')
    with np.errstate(all='ignore'):
        err = np.abs(r - y)
        err = np.where(np.isnan(err), np.inf, err)
        tail = err[:, after]
        out = {
            'rms_after_settling_deg': np.sqrt(np.mean(tail ** 2, axis=1)),
            'peak_after_settling_deg': np.max(tail, axis=1),
            'recovery_time_s': _recovery(t, err, tau_s, bands_deg[0], events, runs),
            'total_variation_deg': np.sum(np.abs(np.diff(dD, axis=1)), axis=1),
            'peak_abs_dD_deg': np.max(np.abs(dD), axis=1),
            'saturation_time_s': tau_s * np.sum(np.abs(dD - dD_demanded) > SATURATION_TOL_DEG,
                                                axis=1),
        }
        finite = np.all(np.isfinite(y), axis=1) & np.all(np.isfinite(dD), axis=1)
        bounded = finite & (np.max(np.abs(np.where(np.isfinite(y), y, np.inf)), axis=1)
                            <= max_abs_roll_deg)
    out['bounded'] = bounded
    for b in bands_deg:
        out[success_key(b)] = bounded & (out['peak_after_settling_deg'] <= b)
    return out


def _recovery(t, err, tau_s, band, events, runs) -> np.ndarray:
    out = np.full(runs, np.nan)
    if events is None:
        return out
    steps = t.size
    outside = err > band
    # Index of the last sample outside the band at or after each sample (-1: none).
    idx = np.where(outside, np.arange(steps), -1)
    last_from = np.maximum.accumulate(idx[:, ::-1], axis=1)[:, ::-1]
    for i, times in enumerate(events):
        worst = np.nan
        for te in times:
            k = int(math.ceil(te / tau_s - 1e-9))
            if k >= steps:
                continue
            last = last_from[i, k]
            if last < 0:
                rec = 0.0
            elif last == steps - 1:
                rec = math.inf
            else:
                rec = max(0.0, t[last] + tau_s - te)
            worst = rec if math.isnan(worst) else max(worst, rec)
        out[i] = worst
    return out

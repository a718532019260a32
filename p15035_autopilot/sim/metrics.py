"""Closed-loop metrics with stated definitions, vectorised over runs.

Every function takes signals of shape (steps,) or (runs, steps) sampled at times t [s]
(t[0] is the start of the step) and returns one value per run. Notation: y is the true
(noise-free) roll phi, r the roll command, e = r - y the tracking error, tau the sample
period, target = r at the last sample, y0 = y at the first sample, step = target - y0.

=========================  ==========================================================
metric                     definition
=========================  ==========================================================
settling_time_s            first sample time after the last sample outside the band
                           |y - target| <= 2 % |step| ("last exit from the band");
                           0 if never outside, inf if outside at the last sample
settling_time_spec_s       the same with the band spec.settling_band_pct (for success;
                           a wider band keeps it meaningful under output noise)
overshoot_pct              100 max(0, max((y - target) sgn(step))) / |step|
rise_time_s                time between the first crossings of y0 + 10 % step and
                           y0 + 90 % step, linearly interpolated between samples;
                           inf if 90 % is never reached
iae_deg_s                  tau sum |e|                      (rectangle rule)
ise_deg2_s                 tau sum e^2
itae_deg_s2                tau sum t |e|
rms_tracking_error_deg     sqrt(mean e^2)
steady_error_deg           |mean of e over the last 10 % of the samples|
control_effort_deg2_s      tau sum dD^2
total_variation_deg        sum |dD(k+1) - dD(k)|            (chattering index)
max_abs_dD_deg             max |dD|
saturated_fraction         fraction of samples whose applied dD differs from the
                           demanded one by more than 1e-12 deg
reaching_step              first k with sgn s(k) != sgn s(k-1) (nan if never or no s)
sliding_band               max |s(k)| for k >= reaching_step   (nan if not reached)
bounded                    every sample finite and max |y| <= spec.max_abs_roll_deg
success                    bounded and settling_time_spec_s <= spec.settling_time_s and
                           overshoot_pct <= spec.overshoot_pct and
                           steady_error_deg <= spec.steady_error_deg
=========================  ==========================================================

The step metrics (settling, overshoot, rise) are nan when |step| < 1e-9 deg.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np

SETTLING_BAND = 0.02
RISE_LOW, RISE_HIGH = 0.1, 0.9
STEADY_TAIL = 0.1
SATURATION_TOL_DEG = 1e-12
BLOCK_RUNS = 256
"""Runs whose metrics :func:`evaluate` computes together: a block's signals and the
metrics' temporaries over 300 steps are 600 kB each (cache-sized), where a whole study
chunk's are 10 MB each (a dozen alive at once: 100 MB more per process)."""


@dataclass(frozen=True)
class Spec:
    """What counts as a successful run.

    Parameters
    ----------
    settling_time_s : float
        Largest admissible 2 % settling time [s].
    overshoot_pct : float
        Largest admissible overshoot [%].
    steady_error_deg : float
        Largest admissible steady roll error [deg].
    max_abs_roll_deg : float
        Bound on |phi| [deg] beyond which a run counts as diverged.
    settling_band_pct : float
        Band of the settling time used for success [% of the step].
    """

    settling_time_s: float = 10.0
    overshoot_pct: float = 20.0
    steady_error_deg: float = 0.2
    max_abs_roll_deg: float = 90.0
    settling_band_pct: float = 100 * SETTLING_BAND

    def __post_init__(self) -> None:
        for name in ('settling_time_s', 'overshoot_pct', 'steady_error_deg',
                     'max_abs_roll_deg', 'settling_band_pct'):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and v > 0):
                raise ValueError(f'spec {name} > 0 failed ({name} = {v!r})')


METRICS = ('rms_tracking_error_deg', 'settling_time_s', 'settling_time_spec_s',
           'overshoot_pct', 'rise_time_s',
           'iae_deg_s', 'ise_deg2_s', 'itae_deg_s2', 'steady_error_deg',
           'control_effort_deg2_s', 'total_variation_deg', 'max_abs_dD_deg',
           'saturated_fraction', 'reaching_step', 'sliding_band')
"""Numeric metrics computed by :func:`evaluate`, in report order."""


def _2d(a) -> np.ndarray:
    return np.atleast_2d(np.asarray(a, dtype=float))


def _tm(a) -> np.ndarray:
    """Return the (steps, runs) view of a (runs, steps) signal (reductions along axis 0).

    The batch simulator records time-major, so this view is contiguous there and a
    reduction over time is an elementwise operation on rows of all runs.
    """
    return _2d(a).T


def _step(Y: np.ndarray, target: np.ndarray):
    y0 = Y[0]
    step = target - y0
    valid = np.abs(step) >= 1e-9
    return y0, np.where(valid, step, np.nan)


def _first(mask: np.ndarray) -> np.ndarray:
    """First index along axis 0 where ``mask`` holds, mask.shape[0] where it never does.

    argmax of a boolean stops at the first True (0 when there is none: told apart by
    reading the mask there), a quarter of the time of a minimum over an index array.
    """
    i = np.argmax(mask, axis=0)
    return np.where(mask[i, np.arange(mask.shape[1])], i, mask.shape[0])


def _last(mask: np.ndarray) -> np.ndarray:
    """Last index along axis 0 where ``mask`` holds, -1 where it never does."""
    n = mask.shape[0]
    i = n - 1 - np.argmax(mask[::-1], axis=0)
    return np.where(mask[i, np.arange(mask.shape[1])], i, -1)


def _target(target, runs: int) -> np.ndarray:
    return np.broadcast_to(np.asarray(target, dtype=float), (runs,))


def settling_time(t, y, target, band: float = SETTLING_BAND, *, deviation=None) -> np.ndarray:
    """Settling time [s]: last exit from the band |y - target| <= band |step|.

    ``deviation``: |y - target| (steps, runs) when already computed (evaluate reuses it).
    """
    t, Y = np.asarray(t, dtype=float), _tm(y)
    target = _target(target, Y.shape[1])
    _, step = _step(Y, target)
    with np.errstate(invalid='ignore'):
        dev = np.abs(Y - target) if deviation is None else deviation
        outside = ~(dev <= band * np.abs(step))
    n = Y.shape[0]
    last = _last(outside)
    after = np.minimum(last + 1, n - 1)
    ts = np.where(last + 1 >= n, np.inf, t[after] - t[0])
    ts = np.where(last >= 0, ts, 0.0)
    return np.where(np.isnan(step), np.nan, ts)


def overshoot_pct(y, target) -> np.ndarray:
    """Overshoot [%] past the target, in the direction of the step."""
    Y = _tm(y)
    target = _target(target, Y.shape[1])
    _, step = _step(Y, target)
    with np.errstate(invalid='ignore'):
        peak = np.max((Y - target) * np.sign(step), axis=0)
        return 100.0 * np.maximum(peak, 0.0) / np.abs(step)


def _crossing(t, Yn, level) -> np.ndarray:
    first = _first(Yn >= level)
    ok = first < Yn.shape[0]
    i = np.where(ok, first, 0)
    cols = np.arange(Yn.shape[1])
    i0 = np.maximum(i - 1, 0)
    y_a, y_b = Yn[i0, cols], Yn[i, cols]
    with np.errstate(invalid='ignore', divide='ignore'):
        frac = np.where(i > 0, (level - y_a) / (y_b - y_a), 0.0)
    tc = t[i0] + frac * (t[i] - t[i0])
    return np.where(ok, tc, np.inf)


def rise_time(t, y, target, low: float = RISE_LOW, high: float = RISE_HIGH) -> np.ndarray:
    """10-90 % rise time [s], crossings interpolated linearly between samples."""
    t, Y = np.asarray(t, dtype=float), _tm(y)
    target = _target(target, Y.shape[1])
    y0, step = _step(Y, target)
    with np.errstate(invalid='ignore'):
        Yn = (Y - y0) / step
    rt = _crossing(t, Yn, high) - _crossing(t, Yn, low)
    return np.where(np.isnan(step), np.nan, rt)


def integral_errors(t, e, tau_s: float) -> dict[str, np.ndarray]:
    """IAE [deg s], ISE [deg^2 s], ITAE [deg s^2] by the rectangle rule."""
    t, E = np.asarray(t, dtype=float), _tm(e)
    ae = np.abs(E)
    return {'iae_deg_s': tau_s * ae.sum(axis=0),
            'ise_deg2_s': tau_s * (E * E).sum(axis=0),
            'itae_deg_s2': tau_s * (ae * (t - t[0])[:, None]).sum(axis=0)}


def rms(e) -> np.ndarray:
    """Root mean square over the samples."""
    E = _tm(e)
    return np.sqrt(np.mean(E * E, axis=0))


def total_variation(u) -> np.ndarray:
    """Return sum |u(k+1) - u(k)| (chattering index of dD) [deg]."""
    return np.sum(np.abs(np.diff(_tm(u), axis=0)), axis=0)


def reaching_step(s) -> np.ndarray:
    """First k at which sgn s(k) differs from sgn s(k-1) (nan if never)."""
    sign = np.sign(_tm(s))
    first = _first(sign[1:] != sign[:-1])
    return np.where(first < sign.shape[0] - 1, first + 1.0, np.nan)


def sliding_band(s) -> np.ndarray:
    """Return max |s(k)| for k at and after the reaching step (nan if not reached)."""
    S = _tm(s)
    k = reaching_step(s)
    idx = np.arange(S.shape[0])
    with np.errstate(invalid='ignore'):
        after = idx[:, None] >= k
    band = np.max(np.where(after, np.abs(S), -np.inf), axis=0)
    return np.where(np.isnan(k), np.nan, band)


def evaluate(t, phi, roll_command, dD, dD_demanded, tau_s: float, *, s=None,
             spec: Spec = Spec()) -> dict[str, np.ndarray]:
    """Every metric of :data:`METRICS` plus ``bounded`` and ``success``, one per run.

    Parameters
    ----------
    t : ndarray, shape (steps,)
        Sample times [s].
    phi : ndarray, shape (runs, steps)
        True roll [deg].
    roll_command : ndarray, shape (steps,) or (runs, steps)
        Roll command [deg].
    dD, dD_demanded : ndarray, shape (runs, steps)
        Applied and demanded elevon difference [deg].
    tau_s : float
        Sample period [s].
    s : ndarray, optional
        Sliding variable; None for laws without one (reaching metrics nan).
    spec : Spec
        Success criteria.
    """
    t = np.asarray(t, dtype=float)
    y = _2d(phi)
    r = np.broadcast_to(np.asarray(roll_command, dtype=float), y.shape)
    dD, dD_demanded = _2d(dD), _2d(dD_demanded)
    s = None if s is None else _2d(s)
    runs = y.shape[0]
    if runs <= 2 * BLOCK_RUNS:       # a tuner's few hundred runs: one block
        return _evaluate(t, y, r, dD, dD_demanded, tau_s, s, spec)
    # Column blocks: each run's metrics depend on its own column only, and every reduction
    # runs along time (one row after another, the same additions in the same order), so
    # the blocks give the whole batch's values to the last bit.
    # Each block is copied time-major and contiguous first: a column block of the
    # batch's (steps, runs) arrays has rows a power of two apart (32 kB at 4096 runs),
    # which the cache maps onto a few sets.

    def block(a, v):
        return None if v is None else np.ascontiguousarray(v[a:a + BLOCK_RUNS].T).T

    parts = [_evaluate(t, block(a, y), r[a:a + BLOCK_RUNS], block(a, dD),
                       block(a, dD_demanded), tau_s, block(a, s), spec)
             for a in range(0, runs, BLOCK_RUNS)]
    return {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}


def _evaluate(t, y, r, dD, dD_demanded, tau_s: float, s, spec: Spec) -> dict[str, np.ndarray]:
    """:func:`evaluate` on one block of runs (2-D arrays (runs, steps)).

    The arithmetic of the single metrics above with fewer passes over the block, each
    rewrite exact: the extremes of y give the overshoot and max |y| (x -> x - c and
    x -> -x keep the order of floats, so max(y - c) is max(y) - c to the last bit, and
    max |y| is max(max y, -min y)); a run is finite where its max |y| and max |dD| are
    (nan and inf carry through max); the last exit from a band is the last sample not
    inside it (argmin of the inside mask, no negated copy); the temporaries are written
    into scratch buffers laid out as the arrays they replace.
    """
    e = r - y
    target = r[:, -1]
    tail = max(1, int(math.ceil(STEADY_TAIL * y.shape[1])))
    Y, E, U = y.T, e.T, dD.T                 # time-major: reductions along axis 0
    n, runs = Y.shape
    mask = np.empty((n, runs), dtype=bool)
    cols = np.arange(runs)
    with np.errstate(all='ignore'):
        y0 = Y[0]
        step = target - y0
        step = np.where(np.abs(step) >= 1e-9, step, np.nan)
        no_step = np.isnan(step)
        E2, AE = E * E, np.abs(E)            # shared by RMS, ISE, IAE and ITAE
        # Scratch laid out as the arrays they replace (a sum along time adds in the
        # order of the memory: pairwise along a contiguous axis, row after row across).
        buf = np.empty_like(Y)
        buf_e = buf if AE.strides == buf.strides else np.empty_like(AE)
        buf_u = buf if U.strides == buf.strides else np.empty_like(U)
        y_max, y_min = np.max(Y, axis=0), np.min(Y, axis=0)
        u_max = np.max(np.abs(U, out=buf_u), axis=0)
        out = {'rms_tracking_error_deg': np.sqrt(np.mean(E2, axis=0))}
        # Settling (both bands): |y - target| once, the band test into the mask.
        dev = np.abs(np.subtract(Y, target, out=buf), out=buf)
        for name, band in (('settling_time_s', SETTLING_BAND),
                           ('settling_time_spec_s', spec.settling_band_pct / 100)):
            inside = np.less_equal(dev, band * np.abs(step), out=mask)
            i = n - 1 - np.argmin(inside[::-1], axis=0)
            last = np.where(~inside[i, cols], i, -1)
            after = np.minimum(last + 1, n - 1)
            ts = np.where(last + 1 >= n, np.inf, t[after] - t[0])
            ts = np.where(last >= 0, ts, 0.0)
            out[name] = np.where(no_step, np.nan, ts)
        peak = np.where(step > 0, y_max - target, -(y_min - target))   # (y - c) * sgn
        out['overshoot_pct'] = 100.0 * np.maximum(peak, 0.0) / np.abs(step)
        Yn = np.divide(np.subtract(Y, y0, out=buf), step, out=buf)
        rise = []
        for level in (RISE_HIGH, RISE_LOW):
            hit = np.greater_equal(Yn, level, out=mask)
            first = np.argmax(hit, axis=0)
            first = np.where(hit[first, cols], first, n)
            ok = first < n
            i = np.where(ok, first, 0)
            i0 = np.maximum(i - 1, 0)
            y_a, y_b = Yn[i0, cols], Yn[i, cols]
            frac = np.where(i > 0, (level - y_a) / (y_b - y_a), 0.0)
            rise.append(np.where(ok, t[i0] + frac * (t[i] - t[i0]), np.inf))
        out['rise_time_s'] = np.where(no_step, np.nan, rise[0] - rise[1])
        out['iae_deg_s'] = tau_s * AE.sum(axis=0)
        out['ise_deg2_s'] = tau_s * E2.sum(axis=0)
        out['itae_deg_s2'] = tau_s * np.multiply(AE, (t - t[0])[:, None],
                                                 out=buf_e).sum(axis=0)
        out['steady_error_deg'] = np.abs(np.mean(E[-tail:], axis=0))
        out['control_effort_deg2_s'] = tau_s * np.sum(np.multiply(U, U, out=buf_u), axis=0)
        dU = np.subtract(U[1:], U[:-1], out=buf_u[1:])
        out['total_variation_deg'] = np.sum(np.abs(dU, out=dU), axis=0)
        out['max_abs_dD_deg'] = u_max
        gap = np.abs(np.subtract(U, dD_demanded.T, out=buf_u), out=buf_u)
        out['saturated_fraction'] = np.mean(np.greater(gap, SATURATION_TOL_DEG, out=mask),
                                            axis=0)
        nan = np.full(runs, np.nan)
        out['reaching_step'] = nan if s is None else reaching_step(s)
        out['sliding_band'] = nan if s is None else sliding_band(s)
        y_abs = np.maximum(y_max, -y_min)
        bounded = np.isfinite(y_abs) & np.isfinite(u_max) & (y_abs <= spec.max_abs_roll_deg)
        out['bounded'] = bounded
        out['success'] = (bounded & (out['settling_time_spec_s'] <= spec.settling_time_s)
                          & (out['overshoot_pct'] <= spec.overshoot_pct)
                          & (out['steady_error_deg'] <= spec.steady_error_deg))
    return {k: out[k] for k in (*METRICS, 'bounded', 'success')}

"""Dryden lateral turbulence (MIL-F-8785C), sampled exactly at the loop rate, seeded.

Two gust components act on the lateral axis:

- the side gust v_g [m/s], forming filter (MIL-F-8785C / MIL-HDBK-1797)
  ``H_v(s) = sigma_v sqrt(L_v / (pi V)) (1 + sqrt(3) (L_v/V) s) / (1 + (L_v/V) s)^2``;
- the roll-rate gust p_g [rad/s],
  ``H_p(s) = sigma_w sqrt(0.8 / V) (pi / (4 b))^(1/6) / (L_w^(1/3) (1 + (4 b / (pi V)) s))``.

Low-altitude intensities and scales (h < 1000 ft, in feet as the specification writes
them): ``sigma_w = 0.1 W20``, ``sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4``,
``L_w = h``, ``L_v = h / (0.177 + 0.000823 h)^1.2``, with the wind at 20 ft ``W20`` = 15 kt
(light) or 30 kt (moderate).

How they enter the discrete model, whose input is dD in degrees and whose states are not
physical (so the coupling gains are modelling assumptions, stated here once):

- **matched**: the side gust's sideslip ``beta_g = v_g / V`` makes a rolling moment
  ``Cl_beta beta_g``; in elevon units that is ``d_m = K_M beta_g`` [deg of dD] with
  ``K_M = Cl_beta / Cl_dD`` = :data:`MATCHED_GAIN` (a typical flying-wing ratio). It adds
  to dD like the constant disturbance.
- **unmatched**: the roll-rate gust, passed through the airframe's roll subsidence
  (time constant :data:`ROLL_TIME_CONSTANT_S`, the model's pole at 0.912) and scaled by
  :data:`UNMATCHED_GAIN`, is a roll-angle perturbation ``d_u`` added to the true roll: it
  does not enter through the input, so no input can cancel it within a sample.

Sampling: each filter is discretised exactly for a white-noise input (Van Loan: the
discrete process noise is the integral of e^{A t} B B^T e^{A^T t} over one sample), so
the samples have the continuous process's covariance at the sample instants; the
white-noise intensity is scaled so that the side gust's variance is ``sigma_v^2``
(``test/test_turbulence.py`` checks the variance and correlation time of long records).
Run seed ``seed`` draws its gusts from ``numpy.random.default_rng((seed, 1))``.

Flight condition (assumed for a small flying wing): airspeed :data:`AIRSPEED_M_S`,
altitude :data:`ALTITUDE_M`, span :data:`SPAN_M`.
"""

from __future__ import annotations

from functools import lru_cache
import math

import numpy as np

KNOT_M_S = 0.514444
FOOT_M = 0.3048
INTENSITIES_KT = {'light': 15.0, 'moderate': 30.0}
"""MIL-F-8785C wind speed at 20 ft, W20 [kt]."""
AIRSPEED_M_S = 15.0
ALTITUDE_M = 50.0
SPAN_M = 1.5
MATCHED_GAIN = 0.25
"""Equivalent dD per degree of gust sideslip, Cl_beta / Cl_dD [deg/deg]."""
UNMATCHED_GAIN = 0.25
"""Fraction of the roll-rate gust the airframe follows (gust roll damping against the
airframe's own; assumed, the same order as :data:`MATCHED_GAIN`)."""
ROLL_TIME_CONSTANT_S = 2.17
"""Roll subsidence of the model: -tau / ln(0.912)."""
CHANNELS = ('matched', 'unmatched', 'both')


def intensities(level: str) -> dict:
    """sigma_v, sigma_w [m/s] and L_v, L_w [m] of a MIL-F-8785C low-altitude level."""
    if level not in INTENSITIES_KT:
        raise ValueError(f'turbulence {level!r}: choose none, {", ".join(INTENSITIES_KT)}')
    h_ft = ALTITUDE_M / FOOT_M
    sigma_w = 0.1 * INTENSITIES_KT[level] * KNOT_M_S
    base = 0.177 + 0.000823 * h_ft
    return {'sigma_v': sigma_w / base ** 0.4, 'sigma_w': sigma_w,
            'L_v': h_ft / base ** 1.2 * FOOT_M, 'L_w': h_ft * FOOT_M}


def _exact(A: np.ndarray, B: np.ndarray, tau_s: float) -> tuple[np.ndarray, np.ndarray]:
    """(Phi, L) with x(k+1) = Phi x(k) + L w(k), w ~ N(0, I): exact for white noise."""
    from scipy.linalg import cholesky, expm
    n = A.shape[0]
    M = np.zeros((2 * n, 2 * n))
    M[:n, :n], M[:n, n:], M[n:, n:] = -A, B @ B.T, A.T
    E = expm(M * tau_s)
    Phi = E[n:, n:].T
    Q = Phi @ E[:n, n:]
    Q = (Q + Q.T) / 2 + 1e-300 * np.eye(n)
    return Phi, cholesky(Q, lower=True)


@lru_cache(maxsize=8)
def filters(level: str, tau_s: float):
    """Discrete forming filters of the matched and unmatched channels of ``level``.

    Returns
    -------
    tuple of (Phi, L, c) per channel
        x(k+1) = Phi x(k) + L w(k) with w(k) ~ N(0, I), channel output c^T x(k) in
        degrees (d_m in deg of dD, d_u in deg of roll).
    """
    from scipy.linalg import solve_continuous_lyapunov
    p = intensities(level)
    V = AIRSPEED_M_S
    T = p['L_v'] / V
    # Side gust: H_v = k (1 + sqrt(3) T s) / (1 + T s)^2, controllable canonical form.
    k = p['sigma_v'] * math.sqrt(p['L_v'] / (math.pi * V))
    Av = np.array([[0.0, 1.0], [-1.0 / T ** 2, -2.0 / T]])
    Bv = np.array([[0.0], [1.0]])
    cv = k * np.array([1.0 / T ** 2, math.sqrt(3.0) / T])
    # White-noise intensity for var(v_g) = sigma_v^2 (the same scale on both channels).
    P = solve_continuous_lyapunov(Av, -Bv @ Bv.T)
    scale = p['sigma_v'] / math.sqrt(cv @ P @ cv)
    deg = 180.0 / math.pi
    matched = (*_exact(Av, Bv * scale, tau_s), cv * MATCHED_GAIN * deg / V)
    # Roll-rate gust K / (1 + Tp s), then the roll subsidence 1 / (1 + Tr s) * Tr.
    Tp = 4.0 * SPAN_M / (math.pi * V)
    K = p['sigma_w'] * math.sqrt(0.8 / V) * (math.pi / (4.0 * SPAN_M)) ** (1 / 6) / (
        p['L_w'] ** (1 / 3))
    Tr = ROLL_TIME_CONSTANT_S
    Ap = np.array([[-1.0 / Tp, 0.0], [1.0, -1.0 / Tr]])     # [p_g; phi_g]
    Bp = np.array([[K / Tp], [0.0]])
    cp = np.array([0.0, UNMATCHED_GAIN * deg])
    unmatched = (*_exact(Ap, Bp * scale, tau_s), cp)
    return matched, unmatched


@lru_cache(maxsize=8)
def _stationary(level: str, tau_s: float) -> tuple:
    """Cholesky factor of each channel's stationary state covariance (P = Phi P Phi^T + L L^T)."""
    from scipy.linalg import solve_discrete_lyapunov
    out = []
    for Phi, L, _c in filters(level, tau_s):
        P = solve_discrete_lyapunov(Phi, L @ L.T)
        out.append(np.linalg.cholesky(P + 1e-300 * np.eye(2)))
    return tuple(out)


@lru_cache(maxsize=4096)
def gusts(level: str, seed: int, steps: int, tau_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Draw the matched d_m [deg of dD] and unmatched d_u [deg of roll] gusts, (steps,) each.

    Both start in their stationary distribution; the draws are
    ``default_rng((seed, 1)).standard_normal((steps + 1, 4))``. The result is cached (a
    study asks for the same run's gusts once per channel and law) and read only. The
    2-state recursion runs on Python floats (a 2 x 2 numpy product per sample costs ten
    times the arithmetic; a battery study draws thousands of runs).
    """
    w = np.random.default_rng((int(seed), 1)).standard_normal((steps + 1, 4))
    out = []
    for (Phi, L, c), S, cols in zip(filters(level, tau_s), _stationary(level, tau_s),
                                    (slice(0, 2), slice(2, 4))):
        x1, x2 = (float(v) for v in S @ w[0, cols])
        (p11, p12), (p21, p22) = Phi.tolist()
        c1, c2 = c.tolist()
        # L w(k + 1) for every k at once, then the recursion.
        drive = (w[1:, cols] @ L.T).tolist()
        y = [0.0] * steps
        for k in range(steps):
            y[k] = c1 * x1 + c2 * x2
            u1, u2 = drive[k]
            x1, x2 = p11 * x1 + p12 * x2 + u1, p21 * x1 + p22 * x2 + u2
        y = np.array(y)
        y.setflags(write=False)
        out.append(y)
    return out[0], out[1]

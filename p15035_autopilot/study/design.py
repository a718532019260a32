"""The paper's design carried out on an identified model: every law's parameters, by rule.

``p15035 identify`` writes the result into the model file's ``design`` mapping
(AutopilotConfig fields) and the numbers it came from into ``design_basis``; the laws
load it whenever ``--model FILE`` is given (:func:`p15035_autopilot.control.autopilot.
apply_model_design`), explicit options overriding. Everything is computed from the
identified linear model and, for one parameter, the identification log; nothing from a
closed-loop flight. The rules:

1. **Sliding and reference poles** (the paper's values, 0.5 and 0.6): (p0, 0.5, 0.5) and
   (p0, 0.6, 0.6, 0.6) when the roll numerator cancels a heading pole p0 (the surface
   must not try to drive a mode roll cannot move), else (0.5, 0.5, 0.5) and the
   controller's default reference poles. lambda denotes the sliding pole 0.5.
2. **Reaching pole** rho = lambda^2 (0.25): the reaching motion decays twice as fast
   (ln rho = 2 ln lambda) as the sliding motion it hands over to, the usual time-scale
   separation of sliding-mode design; with rho = lambda the reaching mode would be as
   slow as the sliding mode and a matched disturbance (a gust's rolling moment) would be
   rejected at the sliding-mode rate only. MR-SMC: ``phi_r = rho``. Gao (17): its linear
   part is s(k+1) = (1 - q tau) s(k), so ``q = (1 - rho) / tau``; ``eps`` stays the
   paper's 0.3 (the switching amplitude eps tau / (c^T b) = 0.06 deg of dD, the same as
   on the paper's model because c^T b = 1 for b = e1).
3. **dsmc-de filter pole** a: the one-step-delayed disturbance estimate is useful only as
   far as it predicts the next sample's disturbance. On the estimation part of the
   identification log the input-referred residual of the roll equation,
   d(k) = (D(q) phi)(k + 1) / g - u(k) (the roll transfer function g z^2 / D(z) after
   the cancellation; the estimate the law forms, c^T b = 1), is filtered by
   d_f(k) = a d_f(k-1) + (1 - a) d(k), and a is the value in [0, z_s] that minimises
   the RMS of d(k + 1) - d_f(k), z_s the model's slowest roll pole (the filter is not
   made slower than the airframe's own slowest roll mode).
4. **PID** (the core's gains, tuned on the printed model, :mod:`p15035_autopilot.laws.pid`):
   kp, ki, kd and ff are scaled by K_printed / K_model, K the largest roll rate of the
   model's unit dD step response (ArduPilot's and PX4's rule: rate-loop gains inversely
   proportional to the control effectiveness, so the loop gain stays the tuned one);
   the time constant and the limits are kept.
5. **LQR**: the state weight acts on roll only (``lqr_q_state = 0``; the heading mode,
   which roll does not see, is left alone and the Riccati equation stays well posed
   because that mode is stable), ``lqr_r_input = 1``; ``lqr_q_roll`` is the smallest
   weight (a quarter-decade grid) with every closed-loop pole but the heading pole and
   the integral mode inside |z| <= 0.6 (the reference-model poles' speed), and
   ``lqr_q_int`` the smallest (same grid) that brings the integral mode to the model's
   slowest roll pole z_s or faster.

Loop rates, stated in continuous time. The paper's per-sample poles (0.5 sliding, 0.6
reference and LQR bound) hold at the **design period** T_d = max(T, ln 2 tau_a / 4), and at
the loop period T they are the same continuous poles, z ** (T / T_d)
(:func:`~p15035_autopilot.model.rates.map_pole`): the sliding time constant is the
paper's T / ln 2 (half the error left after one sample, as fast as the loop permits) but
never below a quarter of tau_a, the time constant of the model's fastest roll mode (the
servo and roll lags; a surface faster than that inverts dynamics the model does not
hold). So a faster loop is a tighter loop, down to that bound. The reaching pole of rule 2
is the paper's 5 Hz one carried by z = exp(sT), rho = 0.25 ** (T / 0.2 s) (= lambda^2 at
5 Hz): the reaching law's gain q = (1 - rho) / T is an input-side gain that the actuator
lag bounds, not the sample rate (measured at 50 Hz on the X8, light turbulence: rho =
lambda^2, q = 27.5 /s, limit-cycles at 3.6-4.3 deg rms; q = 6.5 /s flies 0.42 deg). The
search grid of rule 3 is the 5 Hz scale mapped by exp(sT); eps (a rate) is already
continuous and the PID gains are continuous-time rate-loop gains. On the X8's 5 Hz model
tau_a / 4 = 0.10 s < T / ln 2 = 0.29 s, so T_d = T, every exponent is 1 and the design is
the 5 Hz one bit for bit; at 50 Hz tau_a = 0.20 s, T_d = 0.035 s and lambda = 0.67
(the exp(sT) map of 0.5 would give 0.93: the 5 Hz time scale, measured 1.7 deg against
0.42 deg in light turbulence).
"""

from __future__ import annotations

import math

import numpy as np

from ..model.plant import polynomials
from ..model.rates import map_pole, PAPER_TAU_S

SLIDING_POLE = 0.5
"""The paper's sliding pole lambda (its (0.5, 0.5, 0.5))."""
REFERENCE_POLE = 0.6
"""The package's MR-SMC reference pole (its (0.9044, 0.6, 0.6, 0.6))."""
PAPER_EPS = 0.3
"""The paper's Gao switching gain."""
REACHING_POLE = 0.25
"""The paper's reaching pole at 5 Hz (lambda^2, rule 2), carried to T by exp(sT)."""
AIRFRAME_FRACTION = 0.25
"""The sliding time constant is at least this fraction of the fastest roll mode's."""
_GRID = 10.0 ** np.arange(-3.0, 3.01, 0.25)


def heading_pole(model) -> float | None:
    """Real roll zero in (0.5 at 5 Hz, 1) that is also a pole (the heading pole p0), or None."""
    num, den = polynomials(model)
    zeros = np.roots(np.trim_zeros(num[0], 'f'))
    low = map_pole(0.5, model.tau_s)
    real = zeros[(np.abs(zeros.imag) < 1e-9) & (zeros.real > low) & (zeros.real < 1.0)].real
    if real.size == 0:
        return None
    return float(real.max())


def roll_polynomials(model) -> tuple[np.ndarray, np.ndarray]:
    """Roll numerator and denominator with common roots cancelled (positive powers of z)."""
    num, den = polynomials(model)
    b = np.trim_zeros(num[0], 'f')
    a = np.asarray(den, dtype=float)
    for z in np.roots(b):
        if abs(z) > 1e-9 and abs(np.polyval(a, z)) < 1e-9 * max(1.0, np.max(np.abs(a))):
            b, _ = np.polydiv(b, [1.0, -z])
            a, _ = np.polydiv(a, [1.0, -z])
            b, a = np.real(b), np.real(a)
    return b, a


def slowest_roll_pole(model) -> float:
    """Largest |pole| of the roll transfer function after the cancellation."""
    _, a = roll_polynomials(model)
    return float(np.max(np.abs(np.roots(a))))


def fastest_roll_time_constant(model) -> float:
    """Time constant [s] of the fastest roll pole after the cancellation (0 if deadbeat)."""
    _, a = roll_polynomials(model)
    z = float(np.min(np.abs(np.roots(a))))
    return 0.0 if z < 1e-12 else -model.tau_s / math.log(z)


def design_period(model) -> float:
    """Return the period T_d [s] at which the paper's per-sample poles hold (module notes)."""
    floor = math.log(2.0) * AIRFRAME_FRACTION * fastest_roll_time_constant(model)
    return max(model.tau_s, floor)


def roll_rate_gain(model, duration_s: float = 30.0) -> float:
    """Largest roll rate of the unit dD step response [deg/s per deg]."""
    x = np.zeros(model.n)
    phi = []
    for _ in range(int(round(duration_s / model.tau_s))):
        phi.append(float(model.C[0] @ x))
        x = model.A @ x + model.b
    return float(np.max(np.diff(phi)) / model.tau_s)


def input_residual(model, phi: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Input-referred residual d(k) of the roll equation on a log [deg of dD] (rule 3)."""
    b, a = roll_polynomials(model)
    delay = len(a) - len(b)                 # samples from u to phi
    g = b[0]
    n = len(a) - 1
    phi = np.asarray(phi, dtype=float)
    u = np.asarray(u, dtype=float)
    ks = np.arange(n, len(u) - delay + 1)
    # a(q) phi(k) = sum_i a_i phi(k - i); b(q) u with the same alignment.
    lhs = sum(a[i] * phi[ks - i] for i in range(n + 1))
    rest = sum(b[j] * u[ks - delay - j] for j in range(1, len(b)))
    return (lhs - rest) / g - u[ks - delay]


def filter_pole(d: np.ndarray, upper: float, tau_s: float = PAPER_TAU_S) -> tuple[float, dict]:
    """Rule 3: a in [0, upper] minimising the one-step prediction RMS of d by d_f.

    The grid is 0.01 apart on the 5 Hz scale, mapped to ``tau_s`` (z = exp(sT)).
    """
    import scipy.signal
    upper5 = map_pole(upper, PAPER_TAU_S, from_tau_s=tau_s)
    grid = np.array([map_pole(float(a), tau_s) for a in np.arange(0.0, upper5, 0.01)])
    grid = np.unique(np.concatenate([grid, [upper]]))
    errors = []
    for a in grid:
        d_f = scipy.signal.lfilter([1.0 - a], [1.0, -a], d)
        errors.append(float(np.sqrt(np.mean((d[1:] - d_f[:-1]) ** 2))))
    i = int(np.argmin(errors))
    return float(grid[i]), {'residual_std_deg': float(np.std(d)),
                            'prediction_rms_deg_unfiltered': errors[0],
                            'prediction_rms_deg': errors[i]}


def lqr_weights(model, heading: float | None, slow: float,
                t_d: float | None = None) -> tuple[dict, dict]:
    """Rule 5: (lqr weights by name, closed-loop poles) for ``model``."""
    from ..laws.lqr import LQRIntegral, LQRParams

    def weights(q_roll, q_int):
        return LQRParams(lqr_q_roll=float(q_roll), lqr_q_int=float(q_int), lqr_q_state=0.0,
                         lqr_r_input=1.0)

    def split(q_roll, q_int):
        law = LQRIntegral(model.A, model.b, model.C, model.tau_s, weights(q_roll, q_int))
        poles = sorted(np.abs(law.closed_loop_poles()), reverse=True)
        if heading is not None:
            i = int(np.argmin([abs(p - heading) for p in poles]))
            poles.pop(i)
        return poles[0], poles[1:]          # the integral mode, the rest

    def meets(q_roll, q_int, which):
        # A weight whose Riccati equation scipy cannot solve (ill-conditioned on a
        # fast-rate model) does not meet the condition; the grid goes on.
        try:
            integral, rest = split(q_roll, q_int)
        except (ValueError, np.linalg.LinAlgError):
            return False
        return max(rest) <= bound if which == 'rest' else integral <= slow

    bound = map_pole(REFERENCE_POLE, model.tau_s, from_tau_s=t_d or PAPER_TAU_S)
    q_roll = next((q for q in _GRID if meets(q, 1e-3, 'rest')), _GRID[-1])
    q_int = next((q for q in _GRID if meets(q_roll, q, 'integral')), _GRID[-1])
    integral, rest = split(q_roll, q_int)
    return (weights(q_roll, q_int).values(),
            {'lqr_integral_pole': float(integral), 'lqr_fastest_other_pole_abs':
             float(max(rest))})


def design(model, phi=None, u=None) -> tuple[dict, dict]:
    """Every law's parameters on ``model`` (rules 1-5 of the module notes).

    Parameters
    ----------
    model : LateralModel
        The identified model (shift-register form).
    phi, u : array_like, optional
        Roll [deg] and dD [deg] of the identification log's estimation part; without them
        the dsmc-de filter pole is not designed (rule 3).

    Returns
    -------
    design : dict
        AutopilotConfig fields.
    basis : dict
        The numbers the rules used.
    """
    from ..laws.dsmc import DEParams, GaoParams
    from ..laws.mrsmc import MRSMCParams
    from ..laws.pid import PIDParams
    from ..model.plant import printed_model
    p0 = heading_pole(model)
    tau = model.tau_s
    t_d = design_period(model)
    lam = map_pole(SLIDING_POLE, tau, from_tau_s=t_d)
    ref = map_pole(REFERENCE_POLE, tau, from_tau_s=t_d)
    if p0 is not None:
        sliding = (p0, lam, lam)
        reference = (p0, ref, ref, ref)
    else:
        sliding = (lam, lam, lam)
        reference = tuple(map_pole(z, tau, from_tau_s=t_d)
                          for z in MRSMCParams().reference_poles)
    rho = map_pole(REACHING_POLE, tau)
    gao = GaoParams(sliding_poles=sliding, q_per_s=(1.0 - rho) / model.tau_s, eps=PAPER_EPS)
    out = {**gao.values(),
           **MRSMCParams(sliding_poles=sliding, reference_poles=reference,
                         phi_r=rho).values()}
    slow = slowest_roll_pole(model)
    basis = {'heading_pole': p0, 'sliding_pole': lam, 'reaching_pole': rho,
             'slowest_roll_pole': slow}
    if t_d != tau:      # the 5 Hz basis of the X8 keeps its keys
        basis.update({'design_period_s': t_d,
                      'fastest_roll_time_constant_s': fastest_roll_time_constant(model)})
    if phi is not None and u is not None:
        d = input_residual(model, phi, u)
        a, info = filter_pole(d, min(slow, map_pole(0.99, tau)), tau)
        out.update(DEParams(**gao.values(), de_filter_pole=float(a)).values())
        basis.update(info)
    k_model = roll_rate_gain(model)
    k_printed = roll_rate_gain(printed_model())
    scale = k_printed / k_model
    tuned = PIDParams()          # the printed model's gains, scaled to this model
    out.update(PIDParams(pid_time_constant_s=tuned.pid_time_constant_s,
                         pid_kp_s=tuned.pid_kp_s * scale, pid_ki=tuned.pid_ki * scale,
                         pid_kd_s2=tuned.pid_kd_s2 * scale,
                         pid_ff_s=tuned.pid_ff_s * scale).values())
    basis.update({'roll_rate_gain_deg_s_per_deg': k_model,
                  'printed_roll_rate_gain_deg_s_per_deg': k_printed, 'pid_gain_scale': scale})
    try:
        weights, poles = lqr_weights(model, p0, slow, t_d)
    except (ValueError, np.linalg.LinAlgError) as exc:
        # The other laws' rules stand without rule 5 (the lqr law keeps its defaults).
        basis['lqr_refused'] = str(exc)
    else:
        out.update(weights)
        basis.update(poles)
    return ({k: (list(v) if isinstance(v, tuple) else v) for k, v in out.items()},
            {k: (v if v is None or isinstance(v, str) else float(v)) for k, v in basis.items()
             if not (isinstance(v, float) and math.isnan(v))})

"""Identify the paper's lateral model from flight data: ``p15035 identify``.

The model form is the paper's (Section II): one common n-th order denominator (n = 4 by
default), numerators from dD to roll phi and to yaw psi with one sample of delay, and the
shift-register realisation (5): A in companion form with first row -a1..-an, b = e1,
C = the numerator coefficients, D = 0. Units are the paper's: degrees.

Procedure:

1. Split the log into an estimation part (the first ``1 - validation_fraction``) and a
   held-out validation part.
2. ARX by linear least squares, both outputs in one problem with the common denominator:
   y(k) + a1 y(k-1) + ... + an y(k-n) = b1 u(k-1) + ... + bn u(k-n) for y = phi and psi.
3. Output-error refinement (scipy.optimize.least_squares): the simulated (not one-step
   predicted) outputs of the model, started from the measured past, against the
   measurements; psi is weighted by std(phi)/std(psi) so both outputs count.
4. Report on the held-out part, simulated from its own first samples: VAF and fit per
   output, the poles and zeros, the DC gains; a comparison plot.

Inputs (see :func:`load_log`): this package's CSV trajectories (``p15035 simulate`` and
``p15035 fly``) and MCAP recordings, PX4 ULog and ArduPilot DataFlash logs. Log readers
that know message types and frames live in :mod:`msg_adapters.flight_logs`.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
import json
import math
from pathlib import Path

import numpy as np

from ..model.plant import LateralModel, MODEL_FORMAT, shift_register
from ..model.rates import map_pole, PAPER_TAU_S
from ..system.files import atomic_savefig, atomic_write


class LogError(ValueError):
    """A log file is missing, malformed, or lacks the needed channels."""


@dataclass(frozen=True)
class FlightLog:
    """Uniformly sampled identification data (degrees; u(k) acts from t_k to t_k+1).

    Attributes
    ----------
    t : ndarray
        Sample times [s].
    phi, psi : ndarray
        Roll and yaw (heading, unwrapped) [deg].
    u : ndarray
        Elevon difference dD applied from sample k to k+1 [deg].
    source : str
        What the data came from.
    """

    t: np.ndarray
    phi: np.ndarray
    psi: np.ndarray
    u: np.ndarray
    source: str

    def __post_init__(self) -> None:
        n = len(self.t)
        for name in ('phi', 'psi', 'u'):
            if len(getattr(self, name)) != n:
                raise LogError(f'{self.source}: {name} has {len(getattr(self, name))} samples, '
                               f't has {n}')
        for name in ('t', 'phi', 'psi', 'u'):
            if not np.all(np.isfinite(getattr(self, name))):
                raise LogError(f'{self.source}: non-finite values in {name}')


STRUCTURES = ('heading', 'paper', 'free')
"""``free``: every coefficient free. ``heading``: one real pole p0 of the common
denominator is also a zero of the roll numerator (exact cancellation), i.e. the pole is
the heading's own (psi integrates the bank; roll does not see it), bounded to
p0 <= :data:`HEADING_POLE_MAX` so that (I - A) stays invertible. ``paper``: heading, and
the numerators have the printed model's shape, phi = g z^2 (z - p0), psi = z^2 (m1 z + m2),
so C = [C2, 0] as in (5) (the two-sample reconstruction estimator needs it)."""

HEADING_POLE_MAX = 0.9995
"""Upper bound of the heading pole at 5 Hz (time constant >= 400 s); at another rate the
same time constant, :func:`~p15035_autopilot.model.rates.map_pole` (as the lower bound 0.5)."""
HEADING_POLE_MIN = 0.5
"""Lower bound of the heading pole at 5 Hz."""


def heading_pole_bounds(tau_s: float) -> tuple[float, float]:
    """Bounds of the heading pole at sample period ``tau_s`` (the 5 Hz ones, z = exp(sT))."""
    return map_pole(HEADING_POLE_MIN, tau_s), map_pole(HEADING_POLE_MAX, tau_s)


def _theta_to_poly(theta: np.ndarray, n: int,
                   structure: str = 'free') -> tuple[np.ndarray, np.ndarray]:
    num = np.zeros((2, n + 1))
    if structure == 'free':
        den = np.concatenate([[1.0], theta[:n]])
        num[0, 1:] = theta[n:2 * n]
        num[1, 1:] = theta[2 * n:3 * n]
        return num, den
    p0 = theta[0]
    den = np.polymul([1.0, -p0], np.concatenate([[1.0], theta[1:n]]))
    if structure == 'paper':
        num[0, 1:3] = theta[n] * np.array([1.0, -p0])
        num[1, 1:3] = theta[n + 1:n + 3]
        return num, den
    num[0, 1:] = np.polymul([1.0, -p0], theta[n:2 * n - 1])
    num[1, 1:] = theta[2 * n - 1:3 * n - 1]
    return num, den


def _heading_start(theta_free: np.ndarray, n: int, tau_s: float = PAPER_TAU_S) -> np.ndarray:
    """Heading-structure start from a free fit: deflate the real pole nearest 1."""
    num, den = _theta_to_poly(theta_free, n)
    roots = np.roots(den)
    real = roots[np.abs(roots.imag) < 1e-8].real
    lo, hi = heading_pole_bounds(tau_s)
    p0 = float(real[np.argmin(np.abs(real - 1.0))]) if real.size else map_pole(0.99, tau_s)
    p0 = min(max(p0, lo), hi)
    rest, _ = np.polydiv(den, [1.0, -p0])
    phi, _ = np.polydiv(num[0, 1:], [1.0, -p0])
    return np.concatenate([[p0], np.real(rest[1:]), np.real(phi), num[1, 1:]])


def arx(y: np.ndarray, u: np.ndarray, n: int) -> np.ndarray:
    """Least-squares ARX with a common denominator; theta = (a1..an, b_phi, b_psi).

    Parameters
    ----------
    y : ndarray, shape (N, 2)
        Outputs phi, psi [deg].
    u : ndarray, shape (N,)
        Input dD [deg].
    n : int
        Model order.
    """
    N = len(u)
    if N <= 3 * n + 1:
        raise LogError(f'need more than {3 * n + 1} samples for order {n}, got {N}')
    rows, rhs = [], []
    k = np.arange(n, N)
    U = np.column_stack([u[k - j] for j in range(1, n + 1)])
    zeros = np.zeros_like(U)
    for out in range(2):
        Y = np.column_stack([-y[k - i, out] for i in range(1, n + 1)])
        scale = 1.0 / max(np.std(y[:, out]), 1e-9)
        blocks = [Y, U, zeros] if out == 0 else [Y, zeros, U]
        rows.append(scale * np.hstack(blocks))
        rhs.append(scale * y[k, out])
    theta, *_ = np.linalg.lstsq(np.vstack(rows), np.concatenate(rhs), rcond=None)
    return theta


INITIAL_STATE_SAMPLES = 50
"""The initial state of a free-run simulation is fitted on this many first samples (10 s
at 5 Hz); everything after them is pure simulation from the input."""
INITIAL_STATE_S = 10.0
"""The same window in seconds: at rate N Hz it is round(10 N) samples."""


def simulate_outputs(num: np.ndarray, den: np.ndarray, y: np.ndarray, u: np.ndarray,
                     psi_weight: float = 1.0,
                     init_samples: int = INITIAL_STATE_SAMPLES) -> np.ndarray:
    """Free-run outputs (N, 2) of the shift-register model driven by u.

    The initial state x0 (shared by both outputs, as in the model) is the least-squares
    fit of the free response C A^k x0 to the measured outputs minus the forced response
    over the first ``init_samples`` samples, psi weighted by ``psi_weight``.
    """
    import scipy.signal             # here: the p15035 parser imports this module
    n = den.size - 1
    N = len(u)
    forced = np.column_stack([scipy.signal.lfilter(num[i], den, u) for i in range(2)])
    A = np.zeros((n, n))
    A[0] = -den[1:] / den[0]
    A[1:, :-1] = np.eye(n - 1)
    C = num[:, 1:] / den[0]
    M = min(init_samples, N)
    obs = np.empty((M, 2, n))
    Ak = np.eye(n)
    for k in range(M):
        obs[k] = C @ Ak
        Ak = A @ Ak
    w = np.array([1.0, psi_weight])
    lhs = (obs * w[None, :, None]).reshape(2 * M, n)
    rhs = ((y[:M] - forced[:M]) * w).reshape(2 * M)
    x0, *_ = np.linalg.lstsq(lhs, rhs, rcond=None)
    free = np.empty((N, 2))
    x = x0
    for k in range(N):
        free[k] = C @ x
        x = A @ x
    return forced + free


def output_error(theta0: np.ndarray, y: np.ndarray, u: np.ndarray, n: int,
                 psi_weight: float, structure: str = 'free', tau_s: float = PAPER_TAU_S,
                 init_samples: int = INITIAL_STATE_SAMPLES) -> np.ndarray:
    """Refine theta by output error (scipy.optimize.least_squares, trust region)."""
    import scipy.optimize

    def residuals(theta):
        num, den = _theta_to_poly(theta, n, structure)
        sim = simulate_outputs(num, den, y, u, psi_weight, init_samples)
        r = np.concatenate([sim[:, 0] - y[:, 0], psi_weight * (sim[:, 1] - y[:, 1])])
        # An unstable candidate blows up: cap so the solver can step back.
        return np.clip(np.nan_to_num(r, nan=1e6, posinf=1e6, neginf=-1e6), -1e6, 1e6)
    lower = np.full(theta0.size, -np.inf)
    upper = np.full(theta0.size, np.inf)
    if structure != 'free':
        lower[0], upper[0] = heading_pole_bounds(tau_s)
    sol = scipy.optimize.least_squares(residuals, theta0, method='trf', x_scale='jac',
                                       bounds=(lower, upper), max_nfev=200 * theta0.size)
    return sol.x


def vaf(y: np.ndarray, y_hat: np.ndarray) -> float:
    """Variance accounted for [%]: 100 (1 - var(y - y_hat) / var(y))."""
    return float(100.0 * (1.0 - np.var(y - y_hat) / np.var(y)))


def fit_percent(y: np.ndarray, y_hat: np.ndarray) -> float:
    """Normalised fit [%]: 100 (1 - ||y - y_hat|| / ||y - mean(y)||)."""
    return float(100.0 * (1.0 - np.linalg.norm(y - y_hat) / np.linalg.norm(y - np.mean(y))))


def _resampled_start(log: FlightLog, order: int, rate_hz: float, factor: int, split: int,
                     validation_fraction: float, structure: str) -> np.ndarray:
    """Free-structure theta at ``rate_hz`` from a fit of the log averaged down to 5 Hz.

    Blocks of ``factor`` samples (roll and yaw at the block start, dD averaged over the
    block: its zero-order-hold equivalent) are identified at rate_hz / factor; the model
    is carried to rate_hz exactly (ZOH: the matrix logarithm of [[A, b], [0, 1]] and back),
    giving the numerators and denominator the output error starts from.
    """
    import scipy.linalg
    import scipy.signal
    blocks = split // factor
    n_all = len(log.u) // factor
    slow = FlightLog(log.t[:n_all * factor:factor], log.phi[:n_all * factor:factor],
                     log.psi[:n_all * factor:factor],
                     np.asarray(log.u[:n_all * factor]).reshape(n_all, factor).mean(axis=1),
                     log.source)
    fraction = 1.0 - blocks / n_all
    fit = identify(slow, order, rate_hz / factor, min(max(fraction, 0.05), 0.8),
                   structure=structure)
    m = fit.model
    n = m.n
    big = np.zeros((n + 1, n + 1))
    big[:n, :n], big[:n, n], big[n, n] = m.A, m.b, 1.0
    step = scipy.linalg.expm(np.real(scipy.linalg.logm(big)) / factor)
    num, den = scipy.signal.ss2tf(step[:n, :n], step[:n, n:], m.C, np.zeros((2, 1)))
    num = np.real(num)
    return np.concatenate([np.real(den[1:]), num[0, 1:], num[1, 1:]])


@dataclass
class Identification:
    """An identified model and its held-out report."""

    model: LateralModel
    report: dict
    validation: dict
    estimation: dict | None = None
    """Roll ``phi`` and input ``u`` of the estimation part (for the design's rule 3)."""


MIN_HELD_OUT_ROLL_VAF_PERCENT = 80.0
"""Gate: the model must explain this much of the held-out roll (free-run simulation)."""
MIN_EXCITATION_DEG = 0.1
"""Gate: standard deviation of dD in the estimation part at least this [deg]."""
MAX_INPUT_DEG = 90.0
"""Gate: |dD| beyond this is no elevon deflection (a scaled or garbage channel) [deg]."""
MAX_ROLL_GAIN = 100.0
"""Gate: |steady roll per dD| of the model at most this (finite) [deg/deg]."""


def qualification(result: 'Identification') -> dict:
    """Judge an identification by the gates above; ``{'qualified', 'figures', 'failed'}``.

    Failed gates name their figure and threshold, e.g. ``held-out roll VAF 0.3 % < 80 %``.
    """
    from ..model.plant import check_designable
    report = result.report
    u = np.asarray(result.estimation.get('u', []) if result.estimation else [], dtype=float)
    vaf_phi = report['held_out']['phi']['vaf_percent']
    excitation = float(np.std(u)) if u.size else 0.0
    peak = float(np.max(np.abs(u))) if u.size else 0.0
    gain = report['dc_gains']['phi']
    failed = []
    if not (math.isfinite(vaf_phi) and vaf_phi >= MIN_HELD_OUT_ROLL_VAF_PERCENT):
        failed.append(f'held-out roll VAF {vaf_phi:.1f} % < {MIN_HELD_OUT_ROLL_VAF_PERCENT:g} %')
    if not excitation >= MIN_EXCITATION_DEG:
        failed.append(f'input excitation: std(dD) {excitation:.3g} deg < '
                      f'{MIN_EXCITATION_DEG:g} deg')
    if not peak <= MAX_INPUT_DEG:
        failed.append(f'input |dD| up to {peak:.3g} deg > {MAX_INPUT_DEG:g} deg (not an elevon '
                      'deflection: wrong channel or range?)')
    if not (isinstance(gain, (int, float)) and math.isfinite(gain)
            and abs(gain) <= MAX_ROLL_GAIN):
        failed.append(f'roll gain {gain:.3g} deg/deg outside +-{MAX_ROLL_GAIN:g}')
    try:
        check_designable(result.model, where='identified model')
    except ValueError as exc:
        failed.append(str(exc))
    return {'qualified': not failed, 'failed': failed, 'figures': {
        'held_out_roll_vaf_percent': vaf_phi, 'excitation_std_deg': excitation,
        'max_abs_input_deg': peak, 'roll_gain': gain,
        'thresholds': {'min_held_out_roll_vaf_percent': MIN_HELD_OUT_ROLL_VAF_PERCENT,
                       'min_excitation_std_deg': MIN_EXCITATION_DEG,
                       'max_input_deg': MAX_INPUT_DEG, 'max_roll_gain': MAX_ROLL_GAIN}}}


def identify(log: FlightLog, order: int = 4, rate_hz: float = 5.0,
             validation_fraction: float = 0.3, name: str = 'identified',
             structure: str = 'paper') -> Identification:
    """Fit the paper's model form to a log (see the module notes and :data:`STRUCTURES`)."""
    if structure not in STRUCTURES:
        raise ValueError(f'unknown structure {structure!r}; choose one of {STRUCTURES}')
    from ..model.plant import MAX_MODEL_ORDER
    if not 2 <= order <= MAX_MODEL_ORDER:
        raise ValueError(f'2 <= order <= {MAX_MODEL_ORDER} failed (order = {order})')
    if not 0.05 <= validation_fraction <= 0.8:
        raise ValueError('0.05 <= validation_fraction <= 0.8 failed')
    tau = 1.0 / rate_hz
    dt = np.diff(log.t)
    if dt.size == 0 or not np.allclose(dt, tau, rtol=1e-3, atol=1e-6):
        raise LogError(f'{log.source}: samples must be uniform at {rate_hz:g} Hz '
                       f'(median spacing {np.median(dt) if dt.size else float("nan"):.4g} s)')
    y = np.column_stack([log.phi, log.psi])
    u = np.asarray(log.u, dtype=float)
    N = len(u)
    split = int(round(N * (1.0 - validation_fraction)))
    init = max(1, int(round(INITIAL_STATE_S / tau)))
    need = 2 * init + 10 * order
    if split < need or N - split < need:
        raise LogError(f'{log.source}: {N} samples are too few to estimate and validate '
                       f'order {order} (each part needs {need} or more)')
    if np.std(u[:split]) < 1e-6:
        raise LogError(f'{log.source}: dD does not vary in the estimation part (no excitation)')
    ye, ue = y[:split], u[:split]
    theta_arx = arx(ye, ue, order)
    psi_weight = float(np.std(ye[:, 0]) / max(np.std(ye[:, 1]), 1e-9))
    factor = int(round(PAPER_TAU_S / tau))
    # Faster than 5 Hz: ARX's equation error weights the high frequencies and starts the
    # output error where it diverges; start instead from the 5 Hz fit, resampled.
    theta_start = (_resampled_start(log, order, rate_hz, factor, split, validation_fraction,
                                    structure) if factor >= 2 else theta_arx)
    theta0 = theta_start if structure == 'free' else _heading_start(theta_start, order, tau)
    if structure == 'paper':
        if factor >= 2:     # g and (m1, m2) keeping the DC gains of the resampled start
            rest = theta0[order:2 * order - 1]
            psi = theta0[2 * order - 1:3 * order - 1]
            theta0 = np.concatenate([theta0[:order], [rest.sum()], [psi[0], psi[1:].sum()]])
        else:
            theta0 = np.concatenate([theta0[:order], [theta0[order]],
                                     theta0[2 * order - 1:2 * order + 1]])
    theta = output_error(theta0, ye, ue, order, psi_weight, structure, tau, init)
    num, den = _theta_to_poly(theta, order, structure)
    model = shift_register(num, den, name, tau)
    yv, uv = y[split:], u[split:]
    sim_v = simulate_outputs(num, den, yv, uv, psi_weight, init)
    num_arx, den_arx = _theta_to_poly(theta_arx, order)
    sim_arx = simulate_outputs(num_arx, den_arx, yv, uv, psi_weight, init)
    # Scores on the samples after the initial-state window: pure simulation.
    k0 = min(init, len(uv) // 2)
    per_output = {}
    for i, out in enumerate(('phi', 'psi')):
        per_output[out] = {
            'vaf_percent': vaf(yv[k0:, i], sim_v[k0:, i]),
            'fit_percent': fit_percent(yv[k0:, i], sim_v[k0:, i]),
            'arx_vaf_percent': vaf(yv[k0:, i], sim_arx[k0:, i]),
            'zeros': _complex_list(np.roots(np.trim_zeros(num[i], 'f'))),
        }
    poles = np.linalg.eigvals(model.A)
    try:
        dc = model.dc_gains().tolist()
    except np.linalg.LinAlgError:
        dc = [math.inf, math.inf]
    report = {
        'source': log.source,
        'samples': N,
        'estimation_samples': split,
        'validation_samples': N - split,
        'rate_hz': rate_hz,
        'order': order,
        'structure': structure,
        'held_out': per_output,
        'poles': _complex_list(poles),
        'dc_gains': {'phi': dc[0], 'psi': dc[1]},
        'denominator': den.tolist(),
        'numerators': {'phi': num[0].tolist(), 'psi': num[1].tolist()},
    }
    validation = {'t': log.t[split:], 'y': yv, 'sim': sim_v, 'u': uv}
    return Identification(model, report, validation, {'phi': ye[:, 0], 'u': ue})


def _complex_list(values) -> list:
    out = []
    for z in sorted(np.asarray(values, dtype=complex), key=lambda z: (-abs(z), z.imag)):
        out.append(round(float(z.real), 6) if abs(z.imag) < 1e-9 else
                   [round(float(z.real), 6), round(float(z.imag), 6)])
    return out


def design_poles(model: LateralModel, sliding: float = 0.5, reference: float = 0.6) -> dict:
    """Sliding and MR-SMC reference poles for a design on ``model``.

    Rule 1 of :mod:`p15035_autopilot.study.design`.
    The paper's design on its model keeps one slow mode untouched: the default MR-SMC
    reference poles include the roll zero 0.9044, so the reference roll is a clean
    third-order response. On an identified model with a heading pole p0 that the roll
    numerator cancels, the same rule puts p0 among the sliding poles (the surface does
    not try to drive the heading mode, which roll cannot move) and among the reference
    poles. Without such a zero the paper's defaults are returned ({}).
    """
    from .design import heading_pole
    p0 = heading_pole(model)
    if p0 is None:
        return {}
    return dict(sliding_poles=[p0, sliding, sliding],  # noqa: C408 (declared names)
                reference_poles=[p0, reference, reference, reference])


def write_model(result: Identification, path: Path) -> Path:
    """Write the model YAML that :func:`p15035_autopilot.model.plant.get_model` reads.

    Its ``design`` mapping holds every law's parameters designed on the model (and the
    estimation data) by :func:`p15035_autopilot.study.design.design`, ``design_basis`` the
    numbers the rules used; a model the rules cannot be carried out on gets no design
    and the reason in ``design_basis``. An identification's report carries its gates'
    figures (:func:`qualification`, computed here when the caller did not), so the file
    says whether it may be flown.
    """
    import yaml
    from .design import design
    if 'held_out' in result.report and 'qualification' not in result.report:
        result.report['qualification'] = qualification(result)
    m = result.model
    est = result.estimation or {}
    try:
        values, basis = design(m, est.get('phi'), est.get('u'))
    except (ValueError, np.linalg.LinAlgError) as exc:
        values, basis = {}, {'refused': str(exc)}
    data = {
        'format': MODEL_FORMAT,
        'name': m.name,
        'tau_s': m.tau_s,
        'units': {'input': 'dD = dL - dR [deg]', 'outputs': ['phi [deg]', 'psi [deg]']},
        'realisation': 'shift register (paper eq. 5): A companion, b = e1, C numerators',
        'A': m.A.tolist(),
        'b': m.b.tolist(),
        'C': m.C.tolist(),
        'design': values,
        'design_basis': basis,
        'report': json.loads(json.dumps(result.report)),
    }
    path.parent.mkdir(parents=True, exist_ok=True)
    # libyaml's emitter when built: the same text, 2-10x faster (issue 19's fly).
    atomic_write(path, yaml.dump(data, Dumper=getattr(yaml, 'CSafeDumper', yaml.SafeDumper),
                                 sort_keys=False, default_flow_style=None))
    return path


def comparison_plot(result: Identification, path: Path) -> Path:
    """Measured against simulated phi and psi on the held-out part (PNG)."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    v = result.validation
    fig, ax = plt.subplots(3, 1, sharex=True, figsize=(9, 7))
    for i, (out, label) in enumerate((('phi', 'roll [deg]'), ('psi', 'yaw [deg]'))):
        ax[i].plot(v['t'], v['y'][:, i], 'k', lw=1, label='measured')
        ax[i].plot(v['t'], v['sim'][:, i], 'C1', lw=1,
                   label=f'model (VAF {result.report["held_out"][out]["vaf_percent"]:.1f} %)')
        ax[i].set_ylabel(label)
        ax[i].legend(loc='upper right')
    ax[2].step(v['t'], v['u'], where='post')
    ax[2].set_ylabel('dD [deg]')
    ax[2].set_xlabel('t [s]')
    fig.suptitle('held-out validation (free-run simulation)')
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_savefig(fig, path, dpi=110)
    plt.close(fig)
    return path


# -- logs -----------------------------------------------------------------------------------
def read_csv_log(path: Path) -> FlightLog:
    """Read a CSV trajectory with columns t, phi, psi and dD (degrees)."""
    try:
        with path.open(newline='') as f:
            reader = csv.DictReader(f)
            fields = reader.fieldnames or []
            missing = [c for c in ('t', 'phi', 'psi', 'dD') if c not in fields]
            if missing:
                raise LogError(f'{path}: CSV lacks the columns {", ".join(missing)} '
                               f'(has {", ".join(fields) or "none"})')
            rows = list(reader)
        data = {c: np.array([float(r[c]) for r in rows]) for c in ('t', 'phi', 'psi', 'dD')}
    except (ValueError, TypeError) as exc:
        if isinstance(exc, LogError):
            raise
        raise LogError(f'{path}: malformed CSV ({exc})') from None
    return FlightLog(data['t'], data['phi'], data['psi'], data['dD'], str(path))


def resample(t_att: np.ndarray, phi: np.ndarray, psi: np.ndarray, t_u: np.ndarray,
             u: np.ndarray, rate_hz: float, source: str) -> FlightLog:
    """Put asynchronous attitude and surface samples on a uniform grid.

    Attitude is interpolated at t_k; the input u(k) is the surface command held at
    t_k + tau/2 (zero-order hold), i.e. the command that acted over [t_k, t_k+1].
    """
    if len(t_att) < 2 or len(t_u) < 2:
        raise LogError(f'{source}: too few attitude ({len(t_att)}) or surface ({len(t_u)}) '
                       'samples')
    tau = 1.0 / rate_hz
    # The grid starts on the first attitude sample whose input interval has a command.
    t0 = t_att[0] + tau * max(0.0, math.ceil((t_u[0] - t_att[0] - 0.5 * tau) / tau))
    t1 = min(t_att[-1], t_u[-1]) - tau
    if t1 <= t0:
        raise LogError(f'{source}: attitude and surface samples do not overlap in time')
    grid = t0 + tau * np.arange(int(math.floor((t1 - t0) / tau)) + 1)
    psi_c = np.degrees(np.unwrap(np.radians(psi)))
    idx = np.searchsorted(t_u, grid + 0.5 * tau, side='right') - 1
    idx = np.clip(idx, 0, len(u) - 1)
    return FlightLog(grid - grid[0], np.interp(grid, t_att, phi),
                     np.interp(grid, t_att, psi_c) - np.interp(grid[0], t_att, psi_c),
                     np.asarray(u, dtype=float)[idx], source)

"""The P15035 discrete lateral model (paper Section II) and its simulation step.

Units (an assumption the paper leaves implicit): the input dD = dL - dR and the
outputs roll phi and yaw psi are all in degrees. Sample period tau = 0.2 s (5 Hz).

Two named models are kept:

``printed``
    The realisation (5) exactly as printed (companion form, rounded numbers).
    This is the default.
``factored``
    The state space built with scipy from the factored transfer functions (3)-(4).
    Its slow pole is 0.9981 where the printed A has 0.99778, so DC gains differ
    (about 196/163 against 170/140).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
import math
import warnings

import numpy as np

# scipy.signal is imported where it is used: it pulls in scipy.stats (1.5-3 s here), and
# a node that flies the printed model (5) never needs it (issue 9: restart time).

TAU_S = 0.2
"""Sample period of the paper's discrete model [s]."""

# Factored transfer functions (3)-(4), positive powers of z.
DENOMINATOR_ROOTS = (0.912, 0.9981)
DENOMINATOR_QUADRATIC = (1.0, -0.629, 0.1441)
ROLL_GAIN, ROLL_ZERO = 0.177, 0.9044
YAW_GAIN, YAW_ZERO = -0.056, 1.25

PRINTED_A_ROW = (2.5391, -2.2558, 0.8478, -0.1312)
PRINTED_C = ((0.177, -0.16, 0.0, 0.0), (-0.056, 0.07, 0.0, 0.0))


def steady_state_gain(A, b) -> np.ndarray:
    """Return g = (I - A)^-1 b: the equilibrium state per unit of constant input."""
    A = np.asarray(A, dtype=float)
    return np.linalg.solve(np.eye(A.shape[0]) - A, b)


@dataclass(frozen=True, eq=False)
class LateralModel:
    """Discrete single-input, two-output lateral model x+ = A x + b u, y = C x.

    Parameters
    ----------
    name : str
        Model name (``printed``, ``factored`` or a derived name).
    A : ndarray, shape (n, n)
    b : ndarray, shape (n,)
        Input vector; u is the elevon difference dD [deg].
    C : ndarray, shape (2, n)
        Output matrix; rows give roll phi and yaw psi [deg].
    tau_s : float
        Sample period [s].
    """

    name: str
    A: np.ndarray
    b: np.ndarray
    C: np.ndarray
    tau_s: float = TAU_S

    def __post_init__(self) -> None:
        A = np.array(self.A, dtype=float)
        b = np.array(self.b, dtype=float).reshape(-1)
        C = np.array(self.C, dtype=float)
        n = A.shape[0]
        if A.shape != (n, n) or b.shape != (n,) or C.shape != (2, n):
            raise ValueError(f'inconsistent shapes A{A.shape} b{b.shape} C{C.shape}')
        for arr in (A, b, C):
            arr.setflags(write=False)
        object.__setattr__(self, 'A', A)
        object.__setattr__(self, 'b', b)
        object.__setattr__(self, 'C', C)

    @property
    def n(self) -> int:
        """State dimension."""
        return self.A.shape[0]

    def step(self, x: np.ndarray, u: float) -> np.ndarray:
        """Next state A x + b u."""
        return self.A @ x + self.b * u

    def output(self, x: np.ndarray) -> np.ndarray:
        """Return the outputs [phi, psi] [deg]."""
        return self.C @ x

    def poles(self) -> np.ndarray:
        """Eigenvalues of A."""
        return np.linalg.eigvals(self.A)

    def dc_gains(self) -> np.ndarray:
        """Steady-state gains [phi/dD, psi/dD] = C (I - A)^-1 b."""
        return self.C @ steady_state_gain(self.A, self.b)

    def transfer_functions(self) -> tuple[np.ndarray, np.ndarray]:
        """Numerators (2, n+1) and common denominator (n+1,), positive powers of z."""
        import scipy.signal
        num, den = scipy.signal.ss2tf(self.A, self.b[:, None], self.C, np.zeros((2, 1)))
        return num, den

    def is_shift_register(self) -> bool:
        """Return True for the companion form of (5): b = e1 and x_{i+1}(k) = x_i(k-1)."""
        n = self.n
        e1 = np.eye(n)[0]
        return (np.allclose(self.A[1:, :-1], np.eye(n - 1)) and np.allclose(self.A[1:, -1], 0)
                and np.allclose(self.b / self.b[0], e1))


def factored_polynomials() -> tuple[np.ndarray, np.ndarray]:
    """Numerators (2, 5) and denominator (5,) of (3)-(4), positive powers of z."""
    den = np.polymul(np.poly(DENOMINATOR_ROOTS), DENOMINATOR_QUADRATIC)
    # g z^2 (z - z0) over a quartic: [0, g, -g z0, 0, 0].
    roll = np.array([0.0, ROLL_GAIN, -ROLL_GAIN * ROLL_ZERO, 0.0, 0.0])
    yaw = np.array([0.0, YAW_GAIN, -YAW_GAIN * YAW_ZERO, 0.0, 0.0])
    return np.vstack([roll, yaw]), den


def printed_model() -> LateralModel:
    """Return the realisation (5) as printed in the paper."""
    A = np.vstack([PRINTED_A_ROW, np.eye(4)[:3]])
    return LateralModel('printed', A, np.eye(4)[0], np.array(PRINTED_C))


def factored_model() -> LateralModel:
    """State space of the factored transfer functions (3)-(4), by scipy.signal.tf2ss."""
    import scipy.signal
    num, den = factored_polynomials()
    # tf2ss warns that the leading zero coefficient is "badly conditioned": it is exact.
    with warnings.catch_warnings():
        warnings.simplefilter('ignore', scipy.signal.BadCoefficients)
        A, B, C, _ = scipy.signal.tf2ss(num, den)
    return LateralModel('factored', A, B[:, 0], C)


MODELS = {'printed': printed_model, 'factored': factored_model}


MODEL_FORMAT = 'p15035-lateral-model/1'
"""``format`` key of the model YAML files written by ``p15035 identify``."""

SPIRAL_DOUBLING_S = 10.0
"""A model may have one slow unstable (spiral) pole, doubling in no less than this [s]."""


MAX_MODEL_FILE_BYTES = 256_000
"""Largest model file read (an order-12 model file is about 10 kB)."""
MAX_MODEL_ORDER = 12
"""Largest model order accepted, checked before any eigenvalue or design solve (the
paper's model has 5 states; a 300-state file froze a node for 38 s)."""


class ModelFileError(ValueError):
    """A model file is missing, malformed, or its model cannot be designed on."""


class UnqualifiedModel(ModelFileError):
    """A model file without passing identification figures (``allow_unqualified_model``)."""


def get_model(name: str) -> LateralModel:
    """Model by name (``printed``, ``factored``) or from a model YAML file.

    A file is what ``p15035 identify`` writes (see :func:`load_model_file`); it is read
    once per modification time.
    """
    if name in MODELS:
        return MODELS[name]()
    if name.endswith(('.yaml', '.yml')) or '/' in name:
        return load_model_file(name)
    raise ValueError(f'unknown model {name!r}; choose one of {sorted(MODELS)} '
                     'or give a model YAML file') from None


_FILE_CACHE: dict = {}


def load_model_file(path: str) -> LateralModel:
    """Load and validate a model YAML (keys ``format``, ``name``, ``tau_s``, ``A``, ``b``, ``C``).

    Refused with the reason (ModelFileError): a missing or malformed file, missing keys,
    inconsistent shapes, non-finite numbers, a pole outside the unit circle other than
    one slow real (spiral) pole doubling in at least :data:`SPIRAL_DOUBLING_S`, an
    uncontrollable (A, b) or an unobservable (A, C).
    """
    from pathlib import Path
    import yaml
    p = Path(path)
    try:
        stamp = p.stat().st_mtime_ns
    except OSError:
        raise ModelFileError(f'model file {path} does not exist') from None
    key = (str(p.resolve()), stamp)
    if key in _FILE_CACHE:
        return _FILE_CACHE[key][0]
    if not p.is_file():
        raise ModelFileError(f'model file {path} is not a regular file')
    if p.stat().st_size > MAX_MODEL_FILE_BYTES:
        raise ModelFileError(f'{path}: {p.stat().st_size} bytes, more than a model file '
                             f'holds (at most {MAX_MODEL_FILE_BYTES})')
    try:
        # libyaml's parser when built (the same values; 8x faster: issue 19's fly).
        data = yaml.load(p.read_text(), Loader=getattr(yaml, 'CSafeLoader', yaml.SafeLoader))
    except (yaml.YAMLError, UnicodeDecodeError, RecursionError, OSError) as exc:
        raise ModelFileError(f'{path}: not valid YAML ({type(exc).__name__})') from None
    if not isinstance(data, dict):
        raise ModelFileError(f'{path}: expected a mapping with format, tau_s, A, b, C')
    missing = [k for k in ('format', 'tau_s', 'A', 'b', 'C') if k not in data]
    if missing:
        raise ModelFileError(f'{path}: missing {", ".join(missing)}')
    if data['format'] != MODEL_FORMAT:
        raise ModelFileError(f'{path}: format {data["format"]!r}, expected {MODEL_FORMAT!r}')
    order = len(data['A']) if isinstance(data['A'], list) else 0
    if order > MAX_MODEL_ORDER:
        raise ModelFileError(f'{path}: order {order} > {MAX_MODEL_ORDER} (the largest model '
                             'order accepted)')
    try:
        A = np.array(data['A'], dtype=float)
        b = np.array(data['b'], dtype=float)
        C = np.array(data['C'], dtype=float)
        tau = float(data['tau_s'])
    except (TypeError, ValueError) as exc:
        raise ModelFileError(f'{path}: A, b, C and tau_s must be numbers ({exc})') from None
    if not (np.all(np.isfinite(A)) and np.all(np.isfinite(b)) and np.all(np.isfinite(C))
            and math.isfinite(tau) and tau > 0):
        raise ModelFileError(f'{path}: non-finite entries or tau_s <= 0')
    try:
        model = LateralModel(str(data.get('name', p.stem)), A, b, C, tau)
    except ValueError as exc:
        raise ModelFileError(f'{path}: {exc}') from None
    check_designable(model, where=str(path))
    design = data.get('design') or {}
    if not isinstance(design, dict):
        raise ModelFileError(f'{path}: design must be a mapping of AutopilotConfig fields')
    report = data.get('report') if isinstance(data.get('report'), dict) else {}
    _FILE_CACHE[key] = (model, design, report.get('qualification'))
    return model


def unqualified(name: str) -> str:
    """Return why a model may not be flown unless allowed ('' if it may).

    The built-in models may, and files whose ``report.qualification`` says qualified
    (``p15035 identify``'s gates passed, or a first-principles prior).
    """
    if name in MODELS:
        return ''
    from pathlib import Path
    load_model_file(name)
    p = Path(name)
    q = _FILE_CACHE[(str(p.resolve()), p.stat().st_mtime_ns)][2]
    if not isinstance(q, dict):
        return (f'model file {name} carries no identification figures (report.qualification);'
                ' set allow_unqualified_model to fly it anyway')
    if q.get('qualified') is not True:
        failed = '; '.join(str(f) for f in q.get('failed', [])) or 'not qualified'
        return (f'model file {name} failed its identification gates ({failed}); set '
                'allow_unqualified_model to fly it anyway')
    return ''


def check_qualified(name: str, allow: bool = False) -> None:
    """Refuse (UnqualifiedModel) a model file without passing figures unless ``allow``."""
    reason = '' if allow else unqualified(name)
    if reason:
        raise UnqualifiedModel(reason)


def model_design(name: str) -> dict:
    """Design parameters a model file recommends (its ``design`` mapping; {} for names).

    ``p15035 identify`` writes every law's parameters there (see
    :mod:`p15035_autopilot.study.design`);
    :func:`p15035_autopilot.control.autopilot.apply_model_design`
    applies them.
    """
    if name in MODELS:
        return {}
    from pathlib import Path
    load_model_file(name)
    p = Path(name)
    return dict(_FILE_CACHE[(str(p.resolve()), p.stat().st_mtime_ns)][1])


def check_designable(model: LateralModel, where: str = 'model') -> None:
    """Refuse (ModelFileError) a model that the laws cannot be designed on, with the reason."""
    poles = np.linalg.eigvals(model.A)
    limit = math.exp(model.tau_s * math.log(2.0) / SPIRAL_DOUBLING_S)
    outside = poles[np.abs(poles) >= 1.0]
    spiral_ok = outside.size <= 1 and all(abs(z.imag) < 1e-9 and z.real <= limit
                                          for z in outside)
    if not spiral_ok:
        raise ModelFileError(
            f'{where}: unstable beyond a slow spiral pole: poles outside the unit circle '
            f'{[complex(round(z.real, 5), round(z.imag, 5)) for z in outside]} (at most one '
            f'real pole <= {limit:.4f}, doubling in >= {SPIRAL_DOUBLING_S:g} s, is allowed)')
    n = model.n
    ctrb = np.column_stack([np.linalg.matrix_power(model.A, i) @ model.b for i in range(n)])
    sv = np.linalg.svd(ctrb, compute_uv=False)
    if sv[-1] <= 1e-9 * sv[0]:
        raise ModelFileError(f'{where}: (A, b) is uncontrollable (controllability matrix '
                             f'singular values {sv[0]:.3g} .. {sv[-1]:.3g})')
    obsv = np.vstack([model.C @ np.linalg.matrix_power(model.A, i) for i in range(n)])
    sv = np.linalg.svd(obsv, compute_uv=False)
    if sv[-1] <= 1e-9 * sv[0]:
        raise ModelFileError(f'{where}: (A, C) is unobservable (observability matrix '
                             f'singular values {sv[0]:.3g} .. {sv[-1]:.3g})')


def perturbed(model: LateralModel, *, gain_scale: float = 1.0,
              pole_scale: float = 1.0) -> LateralModel:
    """Return a mismatched plant: input gain scaled, continuous-equivalent poles scaled.

    Each pole z is mapped to s = ln(z)/T, scaled, and mapped back with z = exp(sT),
    i.e. z -> z**pole_scale on the principal branch. The numerator (C) is kept, so
    the zeros are the nominal ones; the input vector is multiplied by ``gain_scale``
    (a matched uncertainty in elevon effectiveness).

    Parameters
    ----------
    model : LateralModel
        Nominal model in companion form.
    gain_scale : float
        Multiplier on elevon effectiveness (> 0).
    pole_scale : float
        Multiplier on the continuous-equivalent poles (> 0).
    """
    if not gain_scale > 0 or not pole_scale > 0:
        raise ValueError('gain_scale and pole_scale must be > 0')
    if not model.is_shift_register():
        raise ValueError('perturbed() needs a companion-form model (b = e1, shift register)')
    poles = np.linalg.eigvals(model.A).astype(complex)
    scaled = np.exp(pole_scale * np.log(poles))
    den = np.real(np.poly(scaled))
    A = np.array(model.A)
    A[0] = -den[1:]
    name = model.name if (gain_scale, pole_scale) == (1.0, 1.0) else (
        f'{model.name}*gain{gain_scale:g}*poles{pole_scale:g}')
    return replace(model, name=name, A=A, b=model.b * gain_scale)


@dataclass
class PlantSimulator:
    """The plant side of the loop: state, matched disturbance and output noise.

    Parameters
    ----------
    model : LateralModel
        The true plant (possibly mismatched against the controller's model).
    x0 : array_like
        Initial state.
    disturbance_deg : float or callable
        Matched additive disturbance on dD [deg]; a callable takes the step k.
    noise_deg : float
        Standard deviation of white noise on the measured phi and psi [deg].
    seed : int
        Seed of the noise generator.
    """

    model: LateralModel
    x0: np.ndarray | None = None
    disturbance_deg: float | object = 0.0
    noise_deg: float = 0.0
    seed: int = 0
    x: np.ndarray = field(init=False)
    k: int = field(init=False, default=0)

    def __post_init__(self) -> None:
        self._rng = np.random.default_rng(self.seed)
        self.reset(self.x0)

    def reset(self, x0: np.ndarray | None = None) -> None:
        """Back to step 0 at state x0 (zeros by default)."""
        self.x = np.zeros(self.model.n) if x0 is None else np.array(x0, dtype=float)
        if self.x.shape != (self.model.n,):
            raise ValueError(f'x0 must have {self.model.n} entries, got {self.x.shape}')
        self.k = 0

    def disturbance(self, k: int) -> float:
        """Return the matched disturbance at step k [deg]."""
        d = self.disturbance_deg
        return float(d(k)) if callable(d) else float(d)

    def true_output(self) -> np.ndarray:
        """Noise-free [phi, psi] [deg]."""
        return self.model.output(self.x)

    def noise(self) -> np.ndarray | float:
        """Draw this sample's output noise on [phi, psi] [deg] (0.0 without noise)."""
        if self.noise_deg > 0:
            return self._rng.normal(0.0, self.noise_deg, size=2)
        return 0.0

    def measure(self) -> np.ndarray:
        """Measured [phi, psi] [deg] with output noise."""
        return self.true_output() + self.noise()

    def advance(self, dD_applied_deg: float) -> None:
        """Apply the (post-limit) elevon difference for one sample."""
        self.x = self.model.step(self.x, dD_applied_deg + self.disturbance(self.k))
        self.k += 1


def shift_register(num: np.ndarray, den: np.ndarray, name: str, tau_s: float) -> LateralModel:
    """Paper-form realisation (5) of numerators (2, n+1) over a monic denominator (n+1,).

    A has first row -den[1:] and ones on the subdiagonal, b = e1, C = num[:, 1:] (the
    leading numerator coefficient must be zero: one sample of delay, D = 0).
    """
    den = np.asarray(den, dtype=float)
    num = np.atleast_2d(np.asarray(num, dtype=float))
    n = den.size - 1
    if not math.isclose(den[0], 1.0):
        num, den = num / den[0], den / den[0]
    if num.shape != (2, n + 1) or np.any(np.abs(num[:, 0]) > 1e-12):
        raise ValueError('numerators must be (2, n+1) with a zero leading coefficient')
    A = np.zeros((n, n))
    A[0] = -den[1:]
    A[1:, :-1] = np.eye(n - 1)
    return LateralModel(name, A, np.eye(n)[0], num[:, 1:], tau_s)


def polynomials(model: LateralModel) -> tuple[np.ndarray, np.ndarray]:
    """Numerators (2, n+1) and denominator (n+1,) of a shift-register model."""
    den = np.concatenate([[1.0], -model.A[0]])
    num = np.hstack([np.zeros((2, 1)), model.C])
    return num, den

"""One lateral controller step: estimator -> law -> mixer, as run at 5 Hz.

This is the single implementation shared by the offline simulator, the ROS
controller node and the MAVLink loop, so that they agree sample for sample; the batch
simulator runs the same laws and estimators (their rows) on many runs at once.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
import functools
import math

import numpy as np

from .estimators import ESTIMATORS, make_estimator, SteadyStateKalman
from .mixer import ElevonCommand, ElevonMixer
from ..laws import lqr as _lqr
from ..laws import pid as _pid
from ..laws.affine import compile_floats
from ..laws.dsmc import DisturbanceEstimatingDSMC, DSMC
from ..laws.dsmc_kf import CaptureHoldDSMC, KalmanDisturbanceDSMC
from ..laws.dsmc_sta import SuperTwistingDSMC
from ..laws.inline import inline_float_ops
from ..laws.law import Estimator, FLOAT_OPS, Law
from ..laws.mrsmc import MRSMC
from ..model.plant import get_model, LateralModel, MODELS
from ..model.surface import check_poles, SURFACES

DEFAULT_SLIDING_POLES = (0.5, 0.5, 0.5)
# One reference pole cancels the roll zero at 0.9044, so the roll reference is a
# clean third-order response (time constant about 0.45 s) instead of overshooting.
DEFAULT_REFERENCE_POLES = (0.9044, 0.6, 0.6, 0.6)


@dataclass(frozen=True)
class AutopilotConfig:
    """Everything that defines a lateral controller.

    Parameters
    ----------
    law : str
        ``dsmc``, ``mrsmc``, ``dsmc-de`` (or a law registered in :data:`LAWS`).
    model : str
        Design model name, ``printed`` (default) or ``factored``.
    q, eps, tau_s : float
        Gao reaching law (17): rate [1/s], switching gain, sample period [s].
    sliding_poles : tuple of float
        Poles of the ideal sliding mode (n-1 of them).
    surface : str
        ``place`` (pole placement) or ``lq`` (LQ-optimal with identity weight).
    reference_poles : tuple of float
        MR-SMC reference-model poles (n of them).
    phi_r : float
        MR-SMC linear reaching-law pole, 0 < phi_r < 1.
    de_filter_pole : float
        dsmc-de disturbance-estimate low-pass pole, 0 <= a < 1.
    boundary_layer : float
        dsmc-kf saturation width replacing sgn(s) [units of s], >= 0 (0: sgn).
    capture_band_deg, release_band_deg, capture_time_s : float
        dsmc-hold mode switch: hold after the estimated roll error has stayed below
        capture_band_deg [deg] for capture_time_s [s]; capture again beyond
        release_band_deg [deg].
    hold_filter_pole, hold_gain, hold_ramp_s : float
        dsmc-hold: disturbance-estimate low-pass pole (0 <= a < 1) and feedback scale
        (0 < kappa <= 1) in full hold, reached gradually over hold_ramp_s [s].
    sta_k1, sta_k2 : float
        dsmc-sta super-twisting gains (:mod:`p15035_autopilot.laws.dsmc_sta`), k1 > 0
        [s^(1/2)/s], k2 >= 0 [s/s^2].
    estimator : str
        ``kalman``, ``reconstruct`` or ``true`` (simulation only).
    process_var_deg2, measurement_var_deg2, disturbance_var_deg2 : float
        Kalman filter noise variances.
    elevon_limit_deg : float
        Per-surface deflection limit [deg] (inf for none).
    trim_deg : float
        Elevon average held for pitch trim [deg].
    pid_time_constant_s, pid_kp, pid_ki, pid_kd, pid_ff : float
        ``pid`` law (see :mod:`p15035_autopilot.laws.pid`): angle-loop time constant [s], rate
        P [deg/(deg/s)], I [deg/deg], D [deg/(deg/s^2)] and feed-forward [deg/(deg/s)].
    pid_integrator_limit_deg, pid_max_rate_deg_s : float
        ``pid`` integrator clamp [deg of dD] and rate-demand limit [deg/s].
    lqr_q_roll, lqr_q_int, lqr_q_state, lqr_r_input : float
        ``lqr`` law weights (see :mod:`p15035_autopilot.laws.lqr`).
    """

    law: str = 'dsmc'
    model: str = 'printed'
    q: float = 0.4
    eps: float = 0.3
    tau_s: float = 0.2
    sliding_poles: tuple = DEFAULT_SLIDING_POLES
    surface: str = 'place'
    reference_poles: tuple = DEFAULT_REFERENCE_POLES
    phi_r: float = 0.5
    de_filter_pole: float = 0.0
    boundary_layer: float = 0.0
    capture_band_deg: float = 0.3
    release_band_deg: float = 1.0
    capture_time_s: float = 1.0
    hold_filter_pole: float = 0.9
    hold_gain: float = 0.5
    hold_ramp_s: float = 2.0
    sta_k1: float = 1.0
    sta_k2: float = 0.5
    estimator: str = 'kalman'
    process_var_deg2: float = 1e-2
    measurement_var_deg2: float = 4e-2
    disturbance_var_deg2: float = 1e-3
    elevon_limit_deg: float = math.inf
    trim_deg: float = 0.0
    pid_time_constant_s: float = _pid.PID_TIME_CONSTANT_S
    pid_kp: float = _pid.PID_KP
    pid_ki: float = _pid.PID_KI
    pid_kd: float = _pid.PID_KD
    pid_ff: float = _pid.PID_FF
    pid_integrator_limit_deg: float = _pid.PID_INTEGRATOR_LIMIT_DEG
    pid_max_rate_deg_s: float = _pid.PID_MAX_RATE_DEG_S
    lqr_q_roll: float = _lqr.LQR_Q_ROLL
    lqr_q_int: float = _lqr.LQR_Q_INTEGRAL
    lqr_q_state: float = _lqr.LQR_Q_STATE
    lqr_r_input: float = _lqr.LQR_R_INPUT

    def with_changes(self, **changes) -> 'AutopilotConfig':
        """Return a copy with some fields changed (not yet validated)."""
        return replace(self, **changes)


DESIGN_FIELDS = ('sliding_poles', 'reference_poles', 'phi_r', 'q', 'eps', 'de_filter_pole',
                 'pid_time_constant_s', 'pid_kp', 'pid_ki', 'pid_kd', 'pid_ff',
                 'lqr_q_roll', 'lqr_q_int', 'lqr_q_state', 'lqr_r_input')
"""AutopilotConfig fields a model file's ``design`` may set (see study/design.py)."""


def apply_model_design(config: AutopilotConfig, explicit=()) -> AutopilotConfig:
    """Return ``config`` with the design values of its model file (``design`` mapping).

    A field named in ``explicit`` (given by the user: a command-line flag, a scenario's
    controller key, a node parameter set away from its default) keeps its value; every
    other design field takes the file's. Named models (printed, factored) have no design
    and ``config`` is returned as it is. An unknown field in the file raises ValueError
    naming it.
    """
    from ..model.plant import model_design
    design = model_design(config.model)
    unknown = sorted(set(design) - set(DESIGN_FIELDS))
    if unknown:
        raise ValueError(f'{config.model}: design sets unknown fields {", ".join(unknown)} '
                         f'(allowed: {", ".join(DESIGN_FIELDS)})')
    changes = {}
    for name, value in design.items():
        if name in explicit:
            continue
        if isinstance(value, (list, tuple)):
            value = tuple(float(v) for v in value)
        changes[name] = value
    return replace(config, **changes) if changes else config


LAWS: dict[str, type] = {
    'dsmc': DSMC,
    'mrsmc': MRSMC,
    'dsmc-de': DisturbanceEstimatingDSMC,
    'pid': _pid.PIDRoll,
    'lqr': _lqr.LQRIntegral,
    'dsmc-kf': KalmanDisturbanceDSMC,
    'dsmc-hold': CaptureHoldDSMC,
    'dsmc-sta': SuperTwistingDSMC,
}
"""The registry: law classes by name, each with ``from_config(config, model)``. A new law
is one module (a :class:`~p15035_autopilot.laws.law.AffineLaw`) and an entry here."""

SLIDING_LAWS = tuple(name for name, law in LAWS.items() if law.sliding)
"""Laws whose sigma is a sliding variable (for the others it is the roll error)."""

_CHOICES = {'law': tuple(LAWS), 'estimator': ESTIMATORS, 'surface': SURFACES}


def validate_config(config: AutopilotConfig) -> tuple[LateralModel, dict[str, Law],
                                                      SteadyStateKalman]:
    """Check every field of ``config`` against its own conditions, whatever the law.

    Every registered law is built from the configuration (and the Kalman filter, whatever
    the estimator), so that a value accepted now can never make a later change of ``law``
    or ``estimator`` fail. Returns the design model, the laws and the Kalman filter built.
    Raises ValueError
    naming the first condition that fails.

    The designs are immutable, so the result is kept for the last configurations with a
    named model (tuning and Monte Carlo build the same controller again and again; a
    model file is read anew each time, its content may have changed).
    """
    try:
        if config.model in MODELS:
            return _validated(config)
    except TypeError:                       # an unhashable field: validate without the cache
        pass
    return _validate(config)


def _validate(config: AutopilotConfig) -> tuple[LateralModel, dict[str, Law],
                                                SteadyStateKalman]:
    for name, choices in _CHOICES.items():
        value = getattr(config, name)
        if value not in choices:
            raise ValueError(f'unknown {name} {value!r}; choose one of {list(choices)}')
    for f in fields(config):
        value = getattr(config, f.name)
        if f.type in ('float', float):
            require_finite_or_inf(f.name, value, allow_inf=f.name == 'elevon_limit_deg')
    model = get_model(config.model)
    if not math.isclose(config.tau_s, model.tau_s):
        raise ValueError(f'tau_s = {config.tau_s} must equal the model sample period '
                         f'{model.tau_s} s')
    check_poles(config.sliding_poles, model.n - 1, what='sliding')
    laws = {name: law.from_config(config, model) for name, law in LAWS.items()}
    kalman = _kalman(config, model)
    ElevonMixer(config.elevon_limit_deg, config.trim_deg)
    return model, laws, kalman


_validated = functools.lru_cache(maxsize=32)(_validate)


def require_finite_or_inf(name: str, value, *, allow_inf: bool = False) -> None:
    """Raise ValueError unless ``value`` is a real number, finite (or +inf if allowed)."""
    try:
        ok = not isinstance(value, bool) and (math.isfinite(value)
                                              or (allow_inf and value == math.inf))
    except TypeError:
        ok = False
    if not ok:
        bound = 'finite or inf' if allow_inf else 'finite'
        raise ValueError(f'{name} must be a {bound} number (got {value!r})')


def _kalman(config: AutopilotConfig, model: LateralModel) -> SteadyStateKalman:
    return SteadyStateKalman(model, process_var_deg2=config.process_var_deg2,
                             measurement_var_deg2=config.measurement_var_deg2,
                             disturbance_var_deg2=config.disturbance_var_deg2)


class StepResult:
    """What one controller step produced (immutable).

    Attributes
    ----------
    command : ElevonCommand
        Mixed, limited elevons; ``command.dD_deg`` is the applied dD [deg].
    sigma : float
        Sliding variable of the law (roll error [deg] for pid and lqr).
    x_hat : ndarray, shape (n,)
        State estimate the law used.
    reference_outputs : ndarray, shape (2,)
        Reference [phi, psi] [deg] of the law (C x_ss(r), or C w for mrsmc).

    The two arrays are made from the step's floats when first read: building small
    arrays costs more than the whole step, and most callers read only the command.
    """

    __slots__ = ('_command', '_sigma', '_x_hat', '_reference_outputs')

    def __init__(self, command: ElevonCommand, sigma: float, x_hat, reference_outputs):
        self._command = command
        self._sigma = sigma
        self._x_hat = x_hat
        self._reference_outputs = reference_outputs

    @property
    def command(self) -> ElevonCommand:
        return self._command

    @property
    def sigma(self) -> float:
        return self._sigma

    @property
    def x_hat(self) -> np.ndarray:
        v = self._x_hat
        if not isinstance(v, np.ndarray):
            v = self._x_hat = np.array(v, dtype=float)
        return v

    @property
    def reference_outputs(self) -> np.ndarray:
        v = self._reference_outputs
        if not isinstance(v, np.ndarray):
            v = self._reference_outputs = np.array(v, dtype=float)
        return v

    def __repr__(self) -> str:
        return (f'StepResult(command={self._command!r}, sigma={self._sigma!r}, '
                f'x_hat={self.x_hat!r}, reference_outputs={self.reference_outputs!r})')


def _names(prefix: str, count: int) -> list[str]:
    return [f'{prefix}{i}' for i in range(count)]


class LateralAutopilot:
    """Estimator, law and mixer of one lateral controller.

    Construction validates the whole configuration (:func:`validate_config`): an invalid
    one raises ValueError naming the condition that failed, before anything is replaced.
    The estimator's and the law's rows are compiled into float arithmetic
    (:func:`~p15035_autopilot.laws.affine.compile_floats`); the step keeps only floats.
    """

    def __init__(self, config: AutopilotConfig):
        self.model, laws, kalman = validate_config(config)
        self.config = config
        self.law: Law = laws[config.law]
        self.estimator: Estimator = (kalman if config.estimator == 'kalman'
                                     else make_estimator(config.estimator, self.model))
        self.mixer = ElevonMixer(config.elevon_limit_deg, config.trim_deg)
        est, law = self.estimator, self.law
        n = self.model.n
        if not est.uses_true_state and np.any(est.rows.block('x_true')):
            raise ValueError(f'estimator {est.name} reads x_true but does not declare it')
        p, t = _names('p', est.size), _names('t', n)     # p: e(k-1), t: x_true(k)
        e, x, m = _names('e', est.size), _names('x', n), _names('m', len(law.memory_names))
        # A law that reads the disturbance estimate takes [x_hat; d_hat] (d0: d_hat).
        self._reads_d = bool(getattr(law, 'reads_disturbance', False))
        xl = x + ['d0'] if self._reads_d else x
        self._uses_true = est.uses_true_state
        out = est.output_rows
        estimate = [('e', est.rows, p + ['u', 'y0', 'y1'] + t),
                    ('x', out.take(0, n), e), ('d', out.take(n, n + 1), e)]
        inputs = [p, 'u', 'y0', 'y1', t if self._uses_true else ()]
        # The first sample after a reset needs x_hat before the law's memory exists
        # (law.start); every other sample runs estimator and law rows in one function.
        self._estimate = compile_floats(estimate, inputs, ('e', 'x', 'd'), 'estimate',
                                        total='e')
        self._law_rows = compile_floats([('l', law.rows, xl + m + ['r'])],
                                        [x, 'd0', m, 'r'] if self._reads_d else [x, m, 'r'],
                                        ('l',), 'law_rows')
        self._fused = compile_floats(estimate + [('l', law.rows, xl + m + ['r'])],
                                     inputs + [m, 'r'], ('e', 'x', 'd', 'l'), 'estimate_law',
                                     total='e')
        self._n = n
        # control/advance with FLOAT_OPS inlined: the same floats, fewer calls per step.
        self._control = inline_float_ops(type(law).control).__get__(law)
        self._advance = inline_float_ops(type(law).advance).__get__(law)
        self.reset()

    def reset(self) -> None:
        """Forget estimator and law history (after a failsafe, say)."""
        self._e = (0.0,) * self.estimator.size
        self._u = 0.0
        self._memory: tuple | None = None
        self._disturbance = 0.0

    @property
    def disturbance_estimate(self) -> float:
        """Return the estimator's matched-disturbance estimate on dD [deg] (last step)."""
        return self._disturbance

    @property
    def law_memory(self) -> dict[str, float]:
        """Return the law's memory after the last step, by name (empty before the first)."""
        if self._memory is None:
            return {}
        return dict(zip(self.law.memory_names, self._memory))

    def step(self, y_deg, roll_ref_deg: float = 0.0, *, x_true=None) -> StepResult:
        """One sample: measured [phi, psi] [deg] and roll reference [deg] in, elevons out.

        The applied (post-limit) dD is fed back to the estimator and the law. The step is
        atomic: an input that is refused (not two finite outputs, a non-finite reference,
        a missing or bad ``x_true`` for the ``true`` estimator) raises ValueError, and a
        step whose result is not finite raises FloatingPointError, both leaving every
        internal state as it was.
        """
        try:
            y0, y1 = y_deg.tolist() if y_deg.__class__ is np.ndarray else y_deg
        except (TypeError, ValueError):
            raise ValueError(f'y_deg must hold [phi, psi], got {y_deg!r}') from None
        if not (y0.__class__ is float and y1.__class__ is float
                and -_HUGE < y0 < _HUGE and -_HUGE < y1 < _HUGE):
            y0, y1 = _finite_float(y0, 'phi'), _finite_float(y1, 'psi')
        r = roll_ref_deg
        if not (r.__class__ is float and -_HUGE < r < _HUGE):
            r = _finite_float(r, 'roll_ref_deg')
        true = _vector(x_true, self._n, 'x_true') if self._uses_true else ()
        law, memory = self.law, self._memory
        if memory is None:
            e, x_hat, d, total = self._estimate(self._e, self._u, y0, y1, true)
            memory = tuple(map(float, law.start(x_hat)))
            lin = (self._law_rows(x_hat, d[0], memory, r) if self._reads_d
                   else self._law_rows(x_hat, memory, r))
        else:
            e, x_hat, d, lin, total = self._fused(self._e, self._u, y0, y1, true, memory, r)
        demanded, pending = self._control(lin, memory, r, FLOAT_OPS)
        # Finite inputs and rows can only give a non-finite value by overflow, which
        # reaches the estimate, sigma or the command (the memory is made of them).
        if not -_HUGE < demanded + total + lin[0] < _HUGE:
            raise FloatingPointError('the estimate or the command overflowed; state left '
                                     'unchanged')
        command = self.mixer.mix(demanded)
        applied = command.dD_deg
        memory = self._advance(lin, memory, pending, demanded, applied, FLOAT_OPS)
        self._e, self._u, self._memory, self._disturbance = e, applied, memory, d[0]
        return StepResult(command, lin[0], x_hat, lin[1:3])


_HUGE = math.inf
"""Comparisons with +-inf reject inf and NaN in one test (NaN compares false)."""


def _finite_float(value, name: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f'{name} must be a number (got {value!r})') from None
    if not math.isfinite(v):
        raise ValueError(f'{name} must be finite (got {v!r})')
    return v


def _vector(x, n: int, name: str) -> tuple:
    if x is None:
        raise ValueError(f'the "true" estimator needs {name}, the plant state '
                         '(simulation only)')
    v = np.asarray(x, dtype=float)
    if v.shape != (n,) or not np.all(np.isfinite(v)):
        raise ValueError(f'{name} must be {n} finite numbers (got {x!r})')
    return tuple(v.tolist())

"""One lateral controller step: estimator -> law -> mixer, as run at 5 Hz.

This is the single implementation shared by the offline simulator, the ROS
controller node and the MAVLink loop, so that they agree sample for sample; the batch
simulator runs the same laws and estimators (their rows) on many runs at once.
"""

from __future__ import annotations

from dataclasses import dataclass
import functools
import math
from typing import Any

import numpy as np

from .estimators import ESTIMATORS, KalmanParams, make_estimator
from .mixer import ElevonCommand, ElevonMixer, MixerParams
from ..laws.dsmc import DisturbanceEstimatingDSMC, DSMC
from ..laws.dsmc_akf import AdaptiveKalmanDSMC
from ..laws.dsmc_kf import CaptureHoldDSMC, KalmanDisturbanceDSMC
from ..laws.dsmc_sta import SuperTwistingDSMC
from ..laws.law import Estimator, FLOAT_OPS, Law
from ..laws.lqr import LQRIntegral
from ..laws.mrsmc import MRSMC
from ..laws.mrsmc_kf import KalmanDisturbanceMRSMC
from ..laws.pid import PIDRoll
from ..model.declare import Declaration, declarations, param
from ..model.plant import get_model, LateralModel, MODELS
from ..model.surface import check_poles, SurfaceParams

LAWS: dict[str, type] = {
    'dsmc': DSMC,
    'mrsmc': MRSMC,
    'dsmc-de': DisturbanceEstimatingDSMC,
    'pid': PIDRoll,
    'lqr': LQRIntegral,
    'dsmc-kf': KalmanDisturbanceDSMC,
    'dsmc-hold': CaptureHoldDSMC,
    'dsmc-sta': SuperTwistingDSMC,
    'mrsmc-kf': KalmanDisturbanceMRSMC,
    'dsmc-akf': AdaptiveKalmanDSMC,
}
"""The registry: law classes by name. A new law is one module (an
:class:`~p15035_autopilot.laws.law.AffineLaw` with a ``Params`` dataclass declaring its
parameters and ``from_config(config, model)``) and an entry here; see docs/parameters.md."""


@dataclass(frozen=True)
class SharedParams:
    """What every controller has, whatever its law (declared here, the one place)."""

    law: str = param('dsmc', why='the control law (a name of the LAWS registry)')
    model: str = param('printed', why='design model: printed (5), factored (3)-(4) or a '
                                      'model YAML file (p15035 identify)')
    tau_s: float = param(0.2, unit='s', low=0.0, low_open=True,
                         why='sample period; must be the design model period')
    estimator: str = param('kalman', choices=ESTIMATORS,
                           why='state estimate the law runs on (true: simulation only)')


SHARED = {d.name: d for d in declarations(SharedParams)}


def law_class(name: str) -> type:
    """Return the registered law class ``name`` (ValueError naming the choices)."""
    try:
        return LAWS[name]
    except (KeyError, TypeError):
        raise ValueError(f'unknown law {name!r}; choose one of {list(LAWS)}') from None


def law_declarations() -> dict[str, Declaration]:
    """Every law parameter of every registered law, by name (first declaration wins)."""
    out: dict[str, Declaration] = {}
    for law in LAWS.values():
        for d in declarations(law.Params):
            out.setdefault(d.name, d)
    return out


def parameter_declarations() -> dict[str, Declaration]:
    """Every AutopilotConfig parameter: shared, estimator, mixer, then the laws'."""
    return {**SHARED, **{d.name: d for d in declarations(KalmanParams)},
            **{d.name: d for d in declarations(MixerParams)}, **law_declarations()}


def renamed() -> dict[str, str]:
    """Old name -> new name of every declaration that says what it was called."""
    return {old: d.name for d in parameter_declarations().values() for old in d.was}


def check_names(names, where: str = '') -> None:
    """Raise ValueError for a name that is not a parameter ("renamed to NEW" for old ones)."""
    known, old = parameter_declarations(), renamed()
    for name in names:
        if name in known:
            continue
        prefix = f'{where}: ' if where else ''
        if name in old:
            raise ValueError(f'{prefix}{name} renamed to {old[name]}')
        raise ValueError(f'{prefix}unknown parameter {name!r}')


@dataclass(frozen=True)
class AutopilotConfig:
    """Everything that defines a lateral controller.

    What is shared (law, design model, sample period, estimator and its variances, mixer)
    plus the flying law's parameters as that law's dataclass (``gains``, a
    ``LAWS[law].Params``; its declared defaults when not given). Build one from flat
    parameter names with :meth:`of` and change it with :meth:`with_changes`; every name
    is the one its declaration gives (``q_per_s``, ``pid_kp_s``...).

    Parameters
    ----------
    law : str
        A law registered in :data:`LAWS`.
    model : str
        Design model name (``printed``, ``factored``) or model file.
    tau_s : float
        Sample period [s] (the model's).
    estimator : str
        ``kalman``, ``reconstruct`` or ``true`` (simulation only).
    kalman : KalmanParams
        Kalman filter noise variances.
    mixer : MixerParams
        Elevon limit and trim.
    gains : dataclass
        The law's parameters (``LAWS[law].Params``).
    """

    law: str = 'dsmc'
    model: str = 'printed'
    tau_s: float = 0.2
    estimator: str = 'kalman'
    kalman: KalmanParams = KalmanParams()
    mixer: MixerParams = MixerParams()
    gains: Any = None

    def __post_init__(self) -> None:
        params = law_class(self.law).Params
        if self.gains is None:
            object.__setattr__(self, 'gains', params())
        elif type(self.gains) is not params:
            raise ValueError(f'gains of {self.law} must be a {params.__name__}, got '
                             f'{type(self.gains).__name__}')

    @classmethod
    def of(cls, **values) -> 'AutopilotConfig':
        """Build from flat parameter names; every value is checked by its declaration.

        Values of parameters the flying law does not declare are checked (with the
        conditions of every law that declares them) and otherwise ignored, so that one
        set of values (a node's, a scenario's) serves every law. An unknown name raises
        ValueError; an old name says what it was renamed to.
        """
        check_names(values)
        law = values.get('law', SHARED['law'].default)
        cls_ = law_class(law)
        known = parameter_declarations()
        checked = {k: known[k].check(v) for k, v in values.items()}
        tau_s = checked.get('tau_s', SHARED['tau_s'].default)
        for other in LAWS.values():
            names = {d.name for d in declarations(other.Params)}
            given = {k: v for k, v in checked.items() if k in names}
            if given and other is not cls_:
                other.Params(**given).check_with(tau_s)

        def part(params):
            names = {d.name for d in declarations(params)}
            return params(**{k: v for k, v in checked.items() if k in names})

        gains = part(cls_.Params)
        gains.check_with(tau_s)
        shared = {k: v for k, v in checked.items() if k in SHARED}
        return cls(**shared, kalman=part(KalmanParams), mixer=part(MixerParams), gains=gains)

    def with_changes(self, **changes) -> 'AutopilotConfig':
        """Return a copy with some parameters changed (flat names; see :meth:`of`)."""
        return AutopilotConfig.of(**{**self.values(), **changes})

    def values(self) -> dict:
        """Every parameter of this controller by name: shared, estimator, mixer, law."""
        return {'law': self.law, 'model': self.model, 'tau_s': self.tau_s,
                'estimator': self.estimator, **self.kalman.values(), **self.mixer.values(),
                **self.gains.values()}

    def __getattr__(self, name: str):
        # Flat read access by the declared name (config.q_per_s); only for names that
        # are not fields, and never during construction or unpickling.
        if name.startswith('_') or name in ('kalman', 'mixer', 'gains'):
            raise AttributeError(name)
        try:
            return self.values()[name]
        except (KeyError, AttributeError):
            raise AttributeError(f'{type(self).__name__} of law {self.__dict__.get("law")!r} '
                                 f'has no parameter {name!r}') from None

    def value(self, name: str):
        """Return one parameter by name (ValueError if this controller has none so named)."""
        values = self.values()
        if name not in values:
            check_names([name])
            raise ValueError(f'law {self.law} has no parameter {name}')
        return values[name]


def design_names() -> tuple:
    """Parameters a model file's ``design`` may set: every law parameter (see study/design.py)."""
    return tuple(law_declarations())


def apply_model_design(config: AutopilotConfig, explicit=()) -> AutopilotConfig:
    """Return ``config`` with the design values of its model file (``design`` mapping).

    A parameter named in ``explicit`` (given by the user: a command-line flag, a
    scenario's controller key, a node parameter set away from its default) keeps its
    value; every other law parameter takes the file's. The sample period ``tau_s``
    becomes the file's (the loop runs at the model's rate) unless ``tau_s`` is in
    ``explicit``. Named models (printed, factored) have no design and ``config`` is
    returned as it is. An unknown name in the file raises ValueError naming it (an old
    one: what it was renamed to).
    """
    from ..model.plant import get_model, model_design
    design = model_design(config.model)
    allowed = design_names()
    check_names(design, config.model)
    unknown = sorted(set(design) - set(allowed))
    if unknown:
        raise ValueError(f'{config.model}: design sets {", ".join(unknown)}, which are not '
                         f'law parameters (allowed: {", ".join(allowed)})')
    changes = {k: v for k, v in design.items() if k not in explicit}
    tau_s = None if config.model in MODELS else get_model(config.model).tau_s
    if tau_s is not None and SHARED['tau_s'].name not in explicit and tau_s != config.tau_s:
        changes[SHARED['tau_s'].name] = tau_s
    return config.with_changes(**changes) if changes else config


SLIDING_LAWS = tuple(name for name, law in LAWS.items() if law.sliding)
"""Laws whose sigma is a sliding variable (for the others it is the roll error)."""


def validate_config(config: AutopilotConfig) -> tuple[LateralModel, Law, Estimator]:
    """Check ``config`` and build its design model, law and estimator.

    Only the flying law is designed (no Riccati solve for a law that is not flying) and
    the Kalman filter only when it is the estimator. Raises ValueError naming the first
    condition that fails. The designs are immutable, so the result is kept for the last
    configurations with a named model (tuning and Monte Carlo build the same controller
    again and again; a model file is read anew each time, its content may have changed).
    """
    try:
        if config.model in MODELS:
            return _validated(config)
    except TypeError:                       # an unhashable field: validate without the cache
        pass
    return _validate(config)


def _validate(config: AutopilotConfig) -> tuple[LateralModel, Law, Estimator]:
    law_class(config.law)
    for name in ('model', 'tau_s', 'estimator'):
        SHARED[name].check(getattr(config, name))
    model = get_model(config.model)
    if not math.isclose(config.tau_s, model.tau_s):
        raise ValueError(f'tau_s = {config.tau_s} must equal the model sample period '
                         f'{model.tau_s} s')
    law = design_law(config, model)
    estimator = make_estimator(config.estimator, model, config.kalman)
    ElevonMixer(config.mixer.elevon_limit_deg, config.mixer.trim_deg)
    return model, law, estimator


_validated = functools.lru_cache(maxsize=32)(_validate)


def design_law(config: AutopilotConfig, model: LateralModel) -> Law:
    """Check the flying law's parameters and design it on ``model`` (ValueError if refused)."""
    config.gains.check_with(config.tau_s)
    if isinstance(config.gains, SurfaceParams):
        check_poles(config.gains.sliding_poles, model.n - 1, what='sliding')
    return LAWS[config.law].from_config(config, model)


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


class LateralAutopilot:
    """Estimator, law and mixer of one lateral controller.

    Construction validates the configuration (:func:`validate_config`): an invalid one
    raises ValueError naming the condition that failed, before anything is replaced.
    The step evaluates the estimator's and the law's rows as one matrix product (the
    rows fused, as the batch simulator does) and then runs the law's own ``control`` and
    ``advance`` on floats (:data:`~p15035_autopilot.laws.law.FLOAT_OPS`).
    """

    def __init__(self, config: AutopilotConfig):
        self.model, self.law, self.estimator = validate_config(config)
        self.config = config
        self.mixer = ElevonMixer(config.mixer.elevon_limit_deg, config.mixer.trim_deg)
        est, law = self.estimator, self.law
        n = self._n = self.model.n
        if not est.uses_true_state and np.any(est.rows.block('x_true')):
            raise ValueError(f'estimator {est.name} reads x_true but does not declare it')
        self._uses_true = est.uses_true_state
        # A law that reads the disturbance estimate takes [x_hat; d_hat].
        self._reads_d = bool(getattr(law, 'reads_disturbance', False))
        m, p = est.size, len(law.memory_names)
        nt = n if self._uses_true else 0
        E = est.rows.matrix[:, :m + 3 + nt]                 # [e(k-1) | u | y | x_true]
        out = est.output_rows.matrix[:n + int(self._reads_d)]     # x_hat (and d_hat) of e
        L = law.rows
        # z = [e(k-1), u, y0, y1, x_true, memory, r] -> [e(k); x_hat; d_hat; lin]
        width = m + 3 + nt + p + 1
        first = np.zeros((m + n + 1, width))
        first[:m, :m + 3 + nt] = E
        first[m:, :m + 3 + nt] = est.output_rows.matrix @ E
        self._first = first[:, :m + 3 + nt]  # e, x_hat, d_hat without the law (k = 0)
        fused = np.zeros((len(L.names), width))
        fused[:, :m + 3 + nt] = L.block('x') @ out @ E
        fused[:, m + 3 + nt:m + 3 + nt + p] = L.block('memory')
        fused[:, -1] = L.block('r')[:, 0]
        self._fused = np.vstack([first, fused])
        self._law_rows = L.matrix            # lin of [x_hat (, d_hat); memory; r]
        self._m = m
        self._Lin, self._Memory = law.Lin, law.Memory
        self._control, self._advance = law.control, law.advance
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
        law, memory, m, n = self.law, self._memory, self._m, self._n
        z = [*self._e, self._u, y0, y1, *true]
        if memory is None:
            values = (self._first @ z).tolist()
            x_hat = values[m:m + n]
            memory = tuple(map(float, law.start(x_hat)))
            xl = values[m:m + n + 1] if self._reads_d else x_hat
            lin = self._Lin._make((self._law_rows @ [*xl, *memory, r]).tolist())
        else:
            z.extend(memory)
            z.append(r)
            values = (self._fused @ z).tolist()
            lin = self._Lin._make(values[m + n + 1:])
        e, x_hat, d = values[:m], values[m:m + n], values[m + n]
        total = sum(e)
        memory = self._Memory._make(memory)
        demanded, pending = self._control(lin, memory, r, FLOAT_OPS)
        # Finite inputs and rows can only give a non-finite value by overflow, which
        # reaches the estimate, sigma or the command (the memory is made of them).
        if not -_HUGE < demanded + total + lin[0] < _HUGE:
            raise FloatingPointError('the estimate or the command overflowed; state left '
                                     'unchanged')
        command = self.mixer.mix(demanded)
        applied = command.dD_deg
        memory = tuple(self._advance(lin, memory, pending, demanded, applied, FLOAT_OPS))
        self._e, self._u, self._memory, self._disturbance = e, applied, memory, d
        return StepResult(command, lin.sigma, x_hat, (lin.phi_ref, lin.psi_ref))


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

"""The one interface of every lateral law and every state estimator.

A **law** (DSMC, MR-SMC, PID, LQR, ...) is written once, in the form the paper writes
it, as a linear part and a small nonlinear part. Per sample k, with the state estimate
x_hat(k) (n), the law's memory m(k) (p) and the roll reference r(k) [deg]:

    lin(k)          = linear(x_hat(k), m(k), r(k))          (numpy, as written)
    u(k), pending   = control(lin(k), m(k), r(k), ops)       (demanded dD [deg])
    m(k + 1)        = advance(lin(k), m(k), pending, u(k), u_applied(k), ops)

A law that sets ``reads_disturbance = True`` receives x = [x_hat(k); d_hat(k)] (n + 1),
the estimator's matched-disturbance estimate appended (0 for estimators without one).
``lin`` starts with sigma (the law's sliding variable, or its roll error) and the law's
reference outputs phi_ref, psi_ref [deg]. m(0) = start(x_hat(0)) after every reset.
``linear`` is turned into :class:`~p15035_autopilot.laws.affine.AffineRows` once, at
construction; ``control`` and ``advance`` are written with ``ops`` (:data:`FLOAT_OPS` or
:data:`ARRAY_OPS`) and plain arithmetic, so that the same lines run on the floats of the
5 Hz controller step and on the (runs,) arrays of the batch simulator.

An **estimator** is linear: with its state e (m) and the applied dD of the previous
sample u(k - 1),

    e(k)      = linear(e(k - 1), u(k - 1), y(k), x_true(k))
    x_hat(k)  = output(e(k)),   d_hat(k) = disturbance(e(k))

(x_true only for the simulation-only ``true`` estimator), all derived into rows the same
way.
"""

from __future__ import annotations

from collections import namedtuple
from dataclasses import dataclass
from functools import cached_property, lru_cache
from types import SimpleNamespace
from typing import Any, ClassVar, Protocol, Sequence

import numpy as np

from .affine import AffineRows
from ..model.declare import Declared

LEAD_OUTPUTS = ('sigma', 'phi_ref', 'psi_ref')
"""Every law's first three outputs."""


class FloatOps:
    """Elementwise helpers on Python floats (the controller step)."""

    @staticmethod
    def sign(v: float) -> float:
        """Return -1.0, 0.0 or 1.0."""
        return 1.0 if v > 0.0 else (-1.0 if v < 0.0 else 0.0)

    @staticmethod
    def clip(v: float, lo: float, hi: float) -> float:
        """Return min(max(v, lo), hi)."""
        return lo if v < lo else (hi if v > hi else v)

    @staticmethod
    def where(condition: bool, a: float, b: float) -> float:
        """Return a if condition else b."""
        return a if condition else b

    abs = staticmethod(abs)  # noqa: A003 (the name numpy uses)


class ArrayOps:
    """The same helpers on numpy arrays (the batch simulator)."""

    sign = staticmethod(np.sign)
    where = staticmethod(np.where)
    abs = staticmethod(np.abs)  # noqa: A003

    @staticmethod
    def clip(v: np.ndarray, lo, hi) -> np.ndarray:
        """Return min(max(v, lo), hi)."""
        return np.minimum(np.maximum(v, lo), hi)


def _namespace(cls) -> SimpleNamespace:
    # The helpers as plain attributes of an instance: one dict lookup per use (a class's
    # staticmethods cost a descriptor call each, which shows at 5 Hz x 5 helpers).
    return SimpleNamespace(**{k: getattr(cls, k) for k in ('sign', 'clip', 'where', 'abs')})


FLOAT_OPS = _namespace(FloatOps)
ARRAY_OPS = _namespace(ArrayOps)


def _expand(blocks: Sequence[tuple[str, int | None]]) -> tuple[str, ...]:
    """Names of the rows of (name, size) blocks: 's', or 'w0', 'w1', ... for a vector."""
    names: list[str] = []
    for name, size in blocks:
        names.extend([name] if size is None else [f'{name}{i}' for i in range(size)])
    return tuple(names)


@lru_cache(maxsize=None)
def named(kind: str, names: tuple) -> type:
    """Return a namedtuple type with fields ``names`` (a law's rows or memory, read by name)."""
    return namedtuple(kind, names)


class Law(Protocol):
    """What the controller step and the batch simulator need of a law."""

    name: str
    sliding: bool
    memory_names: tuple
    rows: AffineRows

    def start(self, x_hat) -> Sequence: ...

    def control(self, lin, memory, r, ops) -> tuple[Any, Any]: ...

    def advance(self, lin, memory, pending, demanded, applied, ops) -> Sequence: ...


class Estimator(Protocol):
    """What the controller step and the batch simulator need of an estimator."""

    name: str
    uses_true_state: bool
    size: int
    rows: AffineRows
    output_rows: AffineRows


@dataclass(frozen=True)
class NoParams(Declared):
    """The parameters of a law that has none of its own."""


class AffineLaw:
    """Base of the laws: derives :attr:`rows` from :meth:`linear`.

    Subclasses set ``name``, ``sliding``, ``outputs`` (blocks after sigma, phi_ref,
    psi_ref), ``memory`` (blocks of the memory) and ``Params`` (the dataclass declaring
    their parameters, :mod:`p15035_autopilot.model.declare`), and write :meth:`linear`,
    :meth:`control` and :meth:`advance`. ``n`` is the model order. ``control`` and
    ``advance`` get ``lin`` as a :attr:`Lin` and the memory as a :attr:`Memory`, so they
    read both by name (``lin.sigma``, ``memory.integrator``).
    """

    name: ClassVar[str]
    Params: ClassVar[type] = NoParams
    sliding: ClassVar[bool] = True
    reads_disturbance: ClassVar[bool] = False
    outputs: ClassVar[tuple] = ()
    memory: ClassVar[tuple] = ()

    @property
    def n(self) -> int:
        """Model order."""
        return np.asarray(self.A).shape[0]

    @cached_property
    def memory_names(self) -> tuple:
        """Names of the memory entries, in order."""
        return _expand(self.memory)

    @cached_property
    def Lin(self) -> type:
        """Return the namedtuple of ``lin``: one field per row of :attr:`rows`."""
        return named('Lin', self.rows.names)

    @cached_property
    def Memory(self) -> type:
        """Return the namedtuple of the memory: one field per entry of :attr:`memory_names`."""
        return named('Memory', self.memory_names)

    def block(self, lin, name: str) -> tuple:
        """Return the entries of the vector output ``name`` of ``lin`` (``w_next0``, ...)."""
        size = dict(self.outputs)[name]
        start = self.rows.index(f'{name}0')
        return tuple(lin[start:start + size])

    @cached_property
    def rows(self) -> AffineRows:
        """Return the rows of lin = rows @ [x_hat; memory; r], derived from linear()."""
        blocks = tuple((name, None) for name in LEAD_OUTPUTS) + tuple(self.outputs)
        inputs = (('x', self.n + int(self.reads_disturbance)),
                  ('memory', len(self.memory_names)), ('r', None))
        return AffineRows.derive(self.linear, inputs, _expand(blocks))

    def linear(self, x: np.ndarray, memory: np.ndarray, r: float) -> Sequence:
        """Linear part of the law: (sigma, phi_ref, psi_ref, *outputs), numpy."""
        raise NotImplementedError

    def start(self, x_hat) -> Sequence:
        """Memory at the first sample after a reset (zeros unless a law says otherwise)."""
        return (0.0,) * len(self.memory_names)

    def control(self, lin, memory, r, ops) -> tuple[Any, Any]:
        """Demanded dD [deg] and whatever :meth:`advance` needs (``pending``)."""
        raise NotImplementedError

    def advance(self, lin, memory, pending, demanded, applied, ops) -> Sequence:
        """Memory of the next sample, given the applied (post-limit) dD [deg]."""
        return memory


class AffineEstimator:
    """Base of the estimators: derives :attr:`rows` and :attr:`output_rows`.

    Subclasses set ``name``, ``size`` (state size m), ``n`` (model order) and write
    :meth:`linear` and :meth:`output` (and :meth:`disturbance` if they estimate one).
    """

    name: ClassVar[str]
    uses_true_state: ClassVar[bool] = False
    size: int
    n: int

    @cached_property
    def rows(self) -> AffineRows:
        """e(k) = rows @ [e(k-1); u(k-1); y(k); x_true(k)], derived from :meth:`linear`."""
        inputs = (('state', self.size), ('u', None), ('y', 2), ('x_true', self.n))
        return AffineRows.derive(lambda e, u, y, t: (self.linear(e, u, y, t),), inputs,
                                 _expand((('e', self.size),)))

    @cached_property
    def output_rows(self) -> AffineRows:
        """[x_hat(k); d_hat(k)] = output_rows @ e(k)."""
        return AffineRows.derive(lambda e: (self.output(e), self.disturbance(e)),
                                 (('state', self.size),), _expand((('x', self.n), ('d', None))))

    def linear(self, e, u: float, y, x_true) -> np.ndarray:
        """Next estimator state, numpy, as written."""
        raise NotImplementedError

    def output(self, e) -> np.ndarray:
        """State estimate x_hat from the estimator state."""
        raise NotImplementedError

    def disturbance(self, e) -> float:
        """Matched-disturbance estimate on dD [deg] (0 for estimators without one)."""
        return 0.0


class LawStepper:
    """Run one law on its own, its linear part evaluated as written (numpy).

    The reference form of a law, for studies and tests: ``command(x_hat, r)`` then
    ``applied(u)`` every sample. :class:`~p15035_autopilot.control.autopilot.LateralAutopilot`
    and the batch simulator must agree with it.
    """

    def __init__(self, law: AffineLaw):
        self.law = law
        self.reset()

    def reset(self) -> None:
        """Start again: the next command calls ``law.start``."""
        self.memory: tuple | None = None
        self.lin: tuple = ()
        self._pending = self._demanded = None

    @property
    def sigma(self) -> float:
        """Return sigma of the last command."""
        return self.lin[0]

    @property
    def reference_outputs(self) -> tuple:
        """(phi_ref, psi_ref) [deg] of the last command."""
        return self.lin[1:3]

    @property
    def state(self) -> dict:
        """Return the memory by name."""
        return dict(zip(self.law.memory_names, self.memory or ()))

    def command(self, x_hat, r: float = 0.0, d_hat: float = 0.0) -> float:
        """Demanded dD [deg] for the estimate x_hat (and d_hat, if the law reads it)."""
        x_hat = np.asarray(x_hat, dtype=float)
        if self.law.reads_disturbance:
            x_hat = np.append(x_hat, float(d_hat))
        if self.memory is None:
            self.memory = tuple(map(float, self.law.start(x_hat[:self.law.n])))
        out = self.law.linear(x_hat, np.array(self.memory), float(r))
        self.lin = tuple(np.concatenate([np.atleast_1d(np.asarray(v, dtype=float)).ravel()
                                         for v in out]).tolist())
        self.lin = self.law.Lin._make(self.lin)
        self._demanded, self._pending = self.law.control(
            self.lin, self.law.Memory._make(self.memory), r, FLOAT_OPS)
        return self._demanded

    def applied(self, u_applied: float) -> None:
        """Take the dD really applied at this sample (after the limits)."""
        self.memory = tuple(map(float, self.law.advance(
            self.lin, self.law.Memory._make(self.memory), self._pending, self._demanded,
            float(u_applied), FLOAT_OPS)))


class EstimatorStepper:
    """Run one estimator on its own, as written (numpy): ``update(y)`` then ``predict(u)``."""

    def __init__(self, estimator: AffineEstimator):
        self.estimator = estimator
        self.reset()

    def reset(self) -> None:
        """Zero state, no previous input."""
        self.e = np.zeros(self.estimator.size)
        self.u = 0.0

    def update(self, y, x_true=None) -> np.ndarray:
        """x_hat(k) from the measured [phi, psi] (and the plant state for ``true``)."""
        est = self.estimator
        if est.uses_true_state and x_true is None:
            raise ValueError(f'the {est.name!r} estimator needs the plant state '
                             '(simulation only)')
        t = np.zeros(est.n) if x_true is None else np.asarray(x_true, dtype=float)
        self.e = np.asarray(est.linear(self.e, self.u, np.asarray(y, dtype=float), t),
                            dtype=float)
        return np.asarray(est.output(self.e), dtype=float)

    @property
    def disturbance_estimate(self) -> float:
        """Matched-disturbance estimate [deg] after the last update."""
        return float(self.estimator.disturbance(self.e))

    def predict(self, u_applied: float) -> None:
        """Record the dD applied at this sample."""
        self.u = float(u_applied)

"""Parameter declarations: one name, default, unit, range and reason per parameter.

Each law, the estimator and the mixer declare their parameters once, in their own module,
as the fields of a small frozen dataclass (the ArduPilot @Range/@Units habit)::

    @dataclass(frozen=True)
    class GaoParams(Declared):
        q_per_s: float = param(0.4, unit='1/s', low=0.0, low_open=True,
                               why="Gao's exponential reaching rate")

Everything else reads the declarations with :func:`declarations` (node descriptors and
tables, config/*.yaml, docs/parameters.md, CLI flags, tune's search space, scenario and
model ``design:`` keys), so a name is written in one place. A condition a range cannot
express (1 - q tau > 0) stays a check of the dataclass, with one message.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields, is_dataclass
import math
from typing import Any

KINDS = ('bool', 'int', 'float', 'str', 'float[]')
"""Kinds of a declared value (ROS: bool, integer, double, string, double array)."""


@dataclass(frozen=True)
class Declaration:
    """What a parameter is: name, kind, default, unit, range or choices, and why.

    ``low``/``high`` are the ends of a number's range (None: unbounded), each closed
    unless ``low_open``/``high_open``. ``tune`` gives the search interval of
    ``p15035 tune`` (``tune_log``: searched in log10); a float[] parameter is searched
    as one repeated pole (see :mod:`p15035_autopilot.study.tune`).
    """

    name: str
    kind: str
    default: Any
    unit: str = ''
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    choices: tuple | None = None
    length: int | None = None
    why: str = ''
    tune: tuple | None = None
    tune_log: bool = False
    was: tuple = ()
    retuned: bool = False

    def condition(self) -> str:
        """Return the range as text, e.g. ``0 < eps`` or ``0 <= hold_filter_pole < 1``."""
        parts = []
        if self.low is not None:
            parts.append(f'{_num(self.low)} {"<" if self.low_open else "<="} ')
        parts.append(self.name)
        if self.high is not None:
            parts.append(f' {"<" if self.high_open else "<="} {_num(self.high)}')
        return ''.join(parts)

    def constraints(self) -> str:
        """Return the allowed values as one line (the ROS descriptor's additional_constraints)."""
        out = []
        if self.choices:
            out.append('one of ' + ', '.join(self.choices))
        if self.low is not None or self.high is not None:
            out.append(self.condition())
        if self.length is not None:
            out.append(f'{self.length} values')
        return '; '.join(out)

    def accepts(self, value) -> bool:
        """Tell whether ``value`` is inside the range (numbers only; no type check)."""
        if self.low is not None and not (value > self.low if self.low_open
                                         else value >= self.low):
            return False
        return self.high is None or (value < self.high if self.high_open
                                     else value <= self.high)

    def check(self, value):
        """Return ``value`` in its core form (float, tuple of float...) or raise ValueError.

        The message names the condition that failed and the value, in one line.
        """
        name, kind = self.name, self.kind
        if kind == 'float[]':
            if isinstance(value, (str, bytes, dict)) or not hasattr(value, '__len__'):
                raise ValueError(f'{name} must be of type {kind}, got {value!r}')
            if not all(_real(v) for v in value):
                raise ValueError(f'{name} must be of type {kind}, got {value!r}')
            value = tuple(float(v) for v in value)
            if not all(math.isfinite(v) for v in value):
                raise ValueError(f'{name} must be finite, got {list(value)!r}')
            if self.length is not None and len(value) != self.length:
                raise ValueError(f'{name} needs {self.length} values, got {len(value)}')
            bad = [v for v in value if not self.accepts(v)]
            if bad:
                raise ValueError(f'{self.condition()} failed for each entry ({name} = '
                                 f'{list(value)!r})')
            return value
        if kind == 'float':
            if not _real(value):
                raise ValueError(f'{name} must be of type {kind}, got {value!r}')
            value = float(value)
            # +inf only where it is the default (a limit that can be "none").
            inf_ok = self.high is None and value == math.inf == self.default
            if not (math.isfinite(value) or inf_ok):
                raise ValueError(f'{name} must be finite, got {value!r}')
        elif kind == 'int':
            if isinstance(value, bool) or not isinstance(value, int):
                raise ValueError(f'{name} must be of type {kind}, got {value!r}')
        elif kind == 'bool':
            if not isinstance(value, bool):
                raise ValueError(f'{name} must be of type {kind}, got {value!r}')
        elif not isinstance(value, str):
            raise ValueError(f'{name} must be of type {kind}, got {value!r}')
        if kind in ('float', 'int') and not self.accepts(value):
            raise ValueError(f'{self.condition()} failed ({name} = {value!r})')
        if self.choices is not None and value not in self.choices:
            raise ValueError(f'{name} must be one of {", ".join(self.choices)}; '
                             f'got {value!r}')
        return value


def _num(v) -> str:
    return f'{v:g}' if isinstance(v, float) else str(v)


def _real(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _kind(default) -> str:
    if isinstance(default, bool):
        return 'bool'
    if isinstance(default, int):
        return 'int'
    if isinstance(default, float):
        return 'float'
    if isinstance(default, str):
        return 'str'
    if isinstance(default, tuple):
        return 'float[]'
    raise TypeError(f'cannot declare a parameter with default {default!r}')


def param(default, *, unit: str = '', low=None, high=None, low_open: bool = False,
          high_open: bool = False, choices=None, why: str = '', tune=None,
          tune_log: bool = False, was: tuple = ()):
    """Return a dataclass field that carries its :class:`Declaration` (name filled in later).

    Parameters
    ----------
    default
        Default value; its type gives the kind (a tuple is a float[] of that length).
    unit : str
        Unit ('' for none); the name ends with it where there is one.
    low, high : float, optional
        Ends of the range; None is unbounded.
    low_open, high_open : bool
        Whether an end is excluded.
    choices : tuple of str, optional
        Allowed values of a string.
    why : str
        One line: what the parameter does and why it has this range.
    tune : (float, float), optional
        Search interval of ``p15035 tune``.
    tune_log : bool
        Search the interval in log10.
    was : tuple of str
        Former names, refused with "renamed to NAME".
    """
    kind = _kind(default)
    meta = {'declaration': {
        'kind': kind, 'default': default, 'unit': unit, 'low': low, 'high': high,
        'low_open': low_open, 'high_open': high_open,
        'choices': None if choices is None else tuple(choices),
        'length': len(default) if kind == 'float[]' else None, 'why': why,
        'tune': None if tune is None else (float(tune[0]), float(tune[1])),
        'tune_log': tune_log, 'was': tuple(was)}}
    return field(default=default, metadata=meta)


def retune(tune=None, tune_log: bool = False):
    """Keep a base class's declaration but change its search interval (None: not tuned).

    For a law that inherits a parameter it does not use (``eps: float = retune()``): the
    name, default, unit, range and reason stay the base's, written once there.
    """
    return field(metadata={'retune': {'tune': None if tune is None else
                                      (float(tune[0]), float(tune[1])),
                                      'tune_log': tune_log}})


_DECLARATIONS: dict[type, tuple[Declaration, ...]] = {}


def declarations(cls_or_instance) -> tuple[Declaration, ...]:
    """Return the declarations of a parameter dataclass, in field order.

    Built once per class (a class's fields do not change once made; Declaration is
    frozen): every config check reads them, 50 times per AutopilotConfig (7 ms each
    before, on a node's parameter path).
    """
    cls = cls_or_instance if isinstance(cls_or_instance, type) else type(cls_or_instance)
    found = _DECLARATIONS.get(cls)
    if found is None:
        if not is_dataclass(cls):
            return ()
        found = _DECLARATIONS[cls] = tuple(
            Declaration(f.name, **f.metadata['declaration'])
            for f in fields(cls) if 'declaration' in f.metadata)
    return found


class Declared:
    """Base of the parameter dataclasses: checks every field against its declaration.

    A subclass adds checks a range cannot express in :meth:`check_more` (and, if they need
    the sample period, :meth:`check_with`).
    """

    def __init_subclass__(cls, **kwargs):
        # retune() fields take the base's declaration (before @dataclass reads them).
        super().__init_subclass__(**kwargs)
        for name, value in list(vars(cls).items()):
            meta = getattr(value, 'metadata', None) or {}
            if 'retune' not in meta:
                continue
            base = next((b.__dataclass_fields__[name] for b in cls.__mro__[1:]
                         if name in getattr(b, '__dataclass_fields__', {})), None)
            if base is None or 'declaration' not in base.metadata:
                raise TypeError(f'{cls.__name__}.{name}: retune() needs a declared base')
            declaration = {**base.metadata['declaration'], **meta['retune'],
                           'retuned': True}
            setattr(cls, name, field(default=base.default,
                                     metadata={'declaration': declaration}))

    def __post_init__(self) -> None:
        for d in declarations(self):
            value = d.check(getattr(self, d.name))
            object.__setattr__(self, d.name, value)
        self.check_more()

    def check_more(self) -> None:
        """Conditions between fields (none by default); raise ValueError."""

    def check_with(self, tau_s: float) -> None:
        """Conditions that need the sample period tau_s [s] (none by default)."""

    def values(self) -> dict:
        """Return the declared values, by name."""
        return {d.name: getattr(self, d.name) for d in declarations(self)}

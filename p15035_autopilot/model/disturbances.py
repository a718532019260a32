"""Disturbance profiles and elevon faults, drawn per run and evaluated over time.

A **profile** is one time function of the disturbance [deg], on one channel:

- ``matched``: added to the elevon difference dD the plant receives (in the range of b);
- ``unmatched``: added to the true roll the sensors see (a roll-angle perturbation, the
  channel of :mod:`~p15035_autopilot.model.turbulence`'s unmatched gust).

With t the sample time [s], t0 = ``time_s``, a = ``size_deg``, T = ``duration_s``::

    constant  a                                          (every t)
    step      a                      for t >= t0,   0 before
    ramp      a min(1, (t - t0) / T) for t >= t0,   0 before (then held at a)
    sine      a sin(2 pi (t - t0) / period_s + phase)  for t >= t0, 0 before
    gust      a (1 - cos(2 pi (t - t0) / T)) / 2     for t0 <= t <= t0 + T, 0 otherwise

A list of profiles is their sum. A **fault** acts where the mixer's per-surface output
meets the plant, unknown to the controller: from t0 on, one elevon (``left`` or
``right``) deflects ``effectiveness`` times its command (``loss``: the lost fraction is
1 - effectiveness) or stays at ``angle_deg`` whatever its command (``stuck``). Each
surface's output is ``gain(k) * command + offset(k)``.

Draws: in a scenario every number may be a constant, ``{uniform: [low, high]}`` or
``{signed_uniform: [low, high]}`` (a random sign times U[low, high]); a fault's surface
may be ``either`` (left or right with equal odds). :func:`draw` takes the run's own
generator and draws the specs in list order, fields in :data:`DRAW_ORDER`, then the
fault; values not drawn consume no numbers.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
import math
from typing import Sequence

import numpy as np

KINDS = ('constant', 'step', 'ramp', 'sine', 'gust')
CHANNELS = ('matched', 'unmatched')
FAULTS = ('loss', 'stuck')
SURFACES = ('left', 'right')
DRAW_ORDER = ('size_deg', 'time_s', 'duration_s', 'period_s', 'phase_deg')
FAULT_DRAW_ORDER = ('time_s', 'loss', 'angle_deg')


@dataclass(frozen=True)
class Profile:
    """One disturbance time function (see the module docstring).

    Parameters
    ----------
    kind : str
        One of :data:`KINDS`.
    channel : str
        ``matched`` (on dD) or ``unmatched`` (on the measured roll).
    size_deg : float
        Value, step size, ramp end value, sine amplitude or gust peak [deg].
    time_s : float
        Start time t0 [s] (>= 0).
    duration_s : float
        Ramp rise time or gust length [s] (> 0 for ramp and gust).
    period_s : float
        Sine period [s] (> 0).
    phase_deg : float
        Sine phase at t0 [deg].
    """

    kind: str
    channel: str = 'matched'
    size_deg: float = 0.0
    time_s: float = 0.0
    duration_s: float = 1.0
    period_s: float = 10.0
    phase_deg: float = 0.0

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f'disturbance kind {self.kind!r}: choose one of {KINDS}')
        if self.channel not in CHANNELS:
            raise ValueError(f'disturbance channel {self.channel!r}: choose one of {CHANNELS}')
        for name in ('size_deg', 'time_s', 'duration_s', 'period_s', 'phase_deg'):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f'disturbance {name} must be finite')
        if self.time_s < 0:
            raise ValueError(f'disturbance time_s >= 0 failed (time_s = {self.time_s})')
        if not (self.duration_s > 0 and self.period_s > 0):
            raise ValueError('disturbance duration_s > 0 and period_s > 0 failed '
                             f'({self.duration_s}, {self.period_s})')

    def values(self, t) -> np.ndarray:
        """Return the profile at the times t [s] (any shape) [deg]."""
        t = np.asarray(t, dtype=float)
        a, t0 = self.size_deg, self.time_s
        after = t >= t0
        if self.kind == 'constant':
            return np.full(t.shape, a)
        if self.kind == 'step':
            return np.where(after, a, 0.0)
        if self.kind == 'ramp':
            return np.where(after, a * np.minimum(1.0, (t - t0) / self.duration_s), 0.0)
        if self.kind == 'sine':
            arg = 2 * math.pi * (t - t0) / self.period_s + math.radians(self.phase_deg)
            return np.where(after, a * np.sin(arg), 0.0)
        inside = after & (t <= t0 + self.duration_s)
        shape = 1.0 - np.cos(2 * math.pi * (t - t0) / self.duration_s)
        return np.where(inside, 0.5 * a * shape, 0.0)

    def value(self, t: float) -> float:
        """Return the profile at one time t [s] [deg] (the arithmetic of :meth:`values`)."""
        return float(self.values(np.array([t]))[0])

    @property
    def event_s(self) -> float | None:
        """Time of the event a recovery is measured from (None for constant and sine)."""
        return self.time_s if self.kind in ('step', 'ramp', 'gust') else None


@dataclass(frozen=True)
class Fault:
    """One elevon's fault from ``time_s`` on (see the module docstring).

    Parameters
    ----------
    kind : str
        ``loss`` (loss of effectiveness) or ``stuck``.
    surface : str
        ``left`` or ``right``.
    time_s : float
        Onset [s] (>= 0).
    loss : float
        Lost fraction of the surface's effectiveness, 0 <= loss <= 1 (``loss``).
    angle_deg : float
        Angle the surface is stuck at [deg] (``stuck``).
    """

    kind: str
    surface: str = 'left'
    time_s: float = 0.0
    loss: float = 0.5
    angle_deg: float = 0.0

    def __post_init__(self) -> None:
        if self.kind not in FAULTS:
            raise ValueError(f'fault kind {self.kind!r}: choose one of {FAULTS}')
        if self.surface not in SURFACES:
            raise ValueError(f'fault surface {self.surface!r}: choose one of {SURFACES} '
                             "(or 'either' in a scenario)")
        if not (math.isfinite(self.time_s) and self.time_s >= 0):
            raise ValueError(f'fault time_s >= 0 failed (time_s = {self.time_s})')
        if not 0.0 <= self.loss <= 1.0:
            raise ValueError(f'fault 0 <= loss <= 1 failed (loss = {self.loss})')
        if not math.isfinite(self.angle_deg):
            raise ValueError('fault angle_deg must be finite')

    def surface_arrays(self, steps: int, tau_s: float) -> tuple[np.ndarray, np.ndarray]:
        """Return gain and offset, each (2, steps) (rows left, right): out = gain cmd + off."""
        t = np.arange(steps) * tau_s
        gain, offset = np.ones((2, steps)), np.zeros((2, steps))
        row = SURFACES.index(self.surface)
        on = t >= self.time_s
        if self.kind == 'loss':
            gain[row, on] = 1.0 - self.loss
        else:
            gain[row, on] = 0.0
            offset[row, on] = self.angle_deg
        return gain, offset

    @property
    def event_s(self) -> float:
        """Onset of the fault [s]."""
        return self.time_s


def sequence(profiles: Sequence[Profile], channel: str, steps: int,
             tau_s: float) -> np.ndarray | None:
    """Sum of the profiles on ``channel`` at samples 0 .. steps-1 [deg] (None: none)."""
    mine = [p for p in profiles if p.channel == channel]
    if not mine:
        return None
    t = np.arange(steps) * tau_s
    total = np.zeros(steps)
    for p in mine:
        total = total + p.values(t)
    return total


def apply_fault(gain, offset, left: float, right: float, k: int) -> float:
    """Return the dD the plant receives at step k for commanded surfaces left, right [deg]."""
    return ((gain[0, k] * left + offset[0, k]) - (gain[1, k] * right + offset[1, k]))


def events(profiles: Sequence[Profile], fault: Fault | None) -> tuple[float, ...]:
    """Sorted event times [s]: steps, ramps and gusts start, and the fault's onset."""
    times = [p.event_s for p in profiles if p.event_s is not None]
    if fault is not None:
        times.append(fault.event_s)
    return tuple(sorted(times))


# --- scenario specs and draws ---------------------------------------------------------------

@dataclass(frozen=True)
class Draw:
    """A per-run draw: U[low, high], times a random sign when ``signed``."""

    low: float
    high: float
    signed: bool = False

    def sample(self, rng: np.random.Generator) -> float:
        """Draw one value (two numbers from ``rng`` when signed: the size, then the sign)."""
        v = float(rng.uniform(self.low, self.high))
        if self.signed:
            v = v if rng.uniform() < 0.5 else -v
        return v


def _value(where: str, v):
    if isinstance(v, dict):
        if len(v) != 1 or next(iter(v)) not in ('uniform', 'signed_uniform'):
            raise ValueError(f'{where}: a draw is written {{uniform: [low, high]}} or '
                             f'{{signed_uniform: [low, high]}}, got {v!r}')
        key, pair = next(iter(v.items()))
        if not isinstance(pair, (list, tuple)) or len(pair) != 2:
            raise ValueError(f'{where}: {key} needs [low, high], got {pair!r}')
        low, high = (_value(where, x) for x in pair)
        if not low <= high:
            raise ValueError(f'{where}: needs low <= high, got [{low}, {high}]')
        return Draw(low, high, key == 'signed_uniform')
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ValueError(f'{where}: expected a finite number, got {v!r}')
    return float(v)


@dataclass(frozen=True)
class ProfileSpec:
    """A profile whose numbers may be :class:`Draw` s (a scenario's ``disturbances`` entry)."""

    kind: str
    channel: str
    values: tuple            # ((field, float | Draw), ...)

    def draw(self, rng: np.random.Generator) -> Profile:
        """Return the profile of one run."""
        given = dict(self.values)
        out = {}
        for name in DRAW_ORDER:
            if name in given:
                v = given[name]
                out[name] = v.sample(rng) if isinstance(v, Draw) else v
        return Profile(self.kind, self.channel, **out)


@dataclass(frozen=True)
class FaultSpec:
    """A fault whose numbers (and surface, ``either``) may be drawn."""

    kind: str
    surface: str
    values: tuple

    def draw(self, rng: np.random.Generator) -> Fault:
        """Return the fault of one run."""
        given = dict(self.values)
        out = {}
        for name in FAULT_DRAW_ORDER:
            if name in given:
                v = given[name]
                out[name] = v.sample(rng) if isinstance(v, Draw) else v
        surface = self.surface
        if surface == 'either':
            surface = SURFACES[int(rng.uniform() < 0.5)]
        return Fault(self.kind, surface, **out)


_PROFILE_FIELDS = tuple(f.name for f in fields(Profile) if f.name not in ('kind', 'channel'))


def parse_profiles(data, where: str = 'plant.disturbances') -> tuple[ProfileSpec, ...]:
    """Validate a list of profile mappings (ValueError naming the entry)."""
    if isinstance(data, dict):
        data = [data]
    if not isinstance(data, (list, tuple)):
        raise ValueError(f'{where}: expected a list of profiles')
    specs = []
    for i, entry in enumerate(data):
        w = f'{where}[{i}]'
        if not isinstance(entry, dict) or 'kind' not in entry:
            raise ValueError(f'{w}: a profile is a mapping with a kind ({KINDS})')
        unknown = sorted(set(entry) - {'kind', 'channel', *_PROFILE_FIELDS})
        if unknown:
            raise ValueError(f'{w}: unknown keys {unknown}; allowed: '
                             f'{["kind", "channel", *_PROFILE_FIELDS]}')
        values = tuple((k, _value(f'{w}.{k}', entry[k])) for k in _PROFILE_FIELDS
                       if k in entry)
        spec = ProfileSpec(str(entry['kind']), str(entry.get('channel', 'matched')), values)
        spec.draw(np.random.default_rng(0))        # a kind or value the profile refuses
        specs.append(spec)
    return tuple(specs)


def parse_fault(data, where: str = 'plant.fault') -> FaultSpec:
    """Validate a fault mapping (ValueError naming the problem)."""
    if not isinstance(data, dict) or 'kind' not in data:
        raise ValueError(f'{where}: a fault is a mapping with a kind ({FAULTS})')
    unknown = sorted(set(data) - {'kind', 'surface', *FAULT_DRAW_ORDER})
    if unknown:
        raise ValueError(f'{where}: unknown keys {unknown}; allowed: '
                         f'{["kind", "surface", *FAULT_DRAW_ORDER]}')
    surface = str(data.get('surface', 'either'))
    if surface not in (*SURFACES, 'either'):
        raise ValueError(f'{where}.surface {surface!r}: choose left, right or either')
    values = tuple((k, _value(f'{where}.{k}', data[k])) for k in FAULT_DRAW_ORDER if k in data)
    spec = FaultSpec(str(data['kind']), surface, values)
    spec.draw(np.random.default_rng(0))
    return spec


def draw(specs: Sequence[ProfileSpec], fault: FaultSpec | None,
         rng: np.random.Generator) -> tuple[tuple[Profile, ...], Fault | None]:
    """Draw one run's profiles (in list order) and fault from its generator."""
    profiles = tuple(s.draw(rng) for s in specs)
    return profiles, (None if fault is None else fault.draw(rng))

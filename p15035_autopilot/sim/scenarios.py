"""Scenario files (YAML) for Monte Carlo studies, loaded with validation.

A scenario fixes the roll command, the run length, the controller options shared by all
laws, the plant (constants or ``{uniform: [low, high]}`` draws per run) and what counts as
success::

    name: robust
    description: gain x U[0.5, 1.5], poles x U[0.7, 1.3], ...
    steps: 300                    # samples at 5 Hz
    reference: step:10            # spec string of p15035_autopilot.model.references
    x0: [0, 0, 0, 0]              # optional initial plant state
    seed: 15035                   # fixes every draw
    controller:                   # AutopilotConfig fields except law
      elevon_limit_deg: 20
    plant:                        # PlantOptions fields except seed
      gain_scale: {uniform: [0.5, 1.5]}
      pole_scale: {uniform: [0.7, 1.3]}
      disturbance_deg: 0.5
      noise_deg: 0.2
      disturbances:               # profiles, p15035_autopilot.model.disturbances
        - {kind: step, time_s: {uniform: [20, 40]}, size_deg: {signed_uniform: [0.3, 0.8]}}
      fault: {kind: loss, surface: either, loss: {uniform: [0.3, 0.7]}, time_s: 20}
    spec:                         # p15035_autopilot.sim.metrics.Spec fields
      settling_time_s: 10

Draws: runs are drawn in blocks of :data:`~p15035_autopilot.model.draws.BLOCK_RUNS` as
array operations (:mod:`p15035_autopilot.model.draws`): run i's uniform fields (in the
order of :class:`PlantOptions` fields), output noise, gusts and jitter are column
``i % 128`` of the block ``i // 128`` streams of ``seed``. Run i's draws therefore depend
only on (seed, i), not on how many runs a study has or how it is chunked, and run i is
reproducible on its own with ``simulate(config, plant=plants[i])`` (its PlantOptions
carry ``seed`` and ``run = i``). The disturbance profiles and the fault are drawn from a
generator of their own, ``default_rng((seed, i, 3))``
(:func:`p15035_autopilot.model.disturbances.draw`), so adding them leaves every other
draw of a scenario as it was.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
import math
from pathlib import Path

import numpy as np
import yaml

from .metrics import Spec
from ..control.autopilot import (apply_model_design, AutopilotConfig, check_names,
                                 LateralAutopilot, parameter_declarations)
from ..model import disturbances as dist
from ..model import draws
from ..model.plant_options import PlantDraws, PlantOptions
from ..model.references import parse_reference, Reference

TOP_KEYS = ('name', 'description', 'steps', 'reference', 'x0', 'seed', 'controller', 'plant',
            'spec')


def _controller_keys() -> tuple:
    return tuple(n for n in parameter_declarations() if n != 'law')


_PLANT_KEYS = tuple(f.name for f in fields(PlantOptions) if f.name not in ('seed', 'run'))
_DRAWABLE = ('gain_scale', 'pole_scale', 'disturbance_deg', 'disturbance_sine_deg',
             'disturbance_period_s', 'noise_deg')
MAX_STEPS = 1_000_000
"""Longest run [samples] (55 h at 5 Hz); memory for runs x steps is checked by the caller."""
MAX_FILE_BYTES = 1_000_000
"""Largest scenario file read (the shipped ones are under 2 kB)."""


class ScenarioError(ValueError):
    """A scenario file is missing, malformed or describes an invalid setup."""


@dataclass(frozen=True)
class Uniform:
    """A per-run draw from U[low, high]."""

    low: float
    high: float


@dataclass(frozen=True, eq=False)
class Scenario:
    """A validated scenario (see the module docstring for the file format)."""

    name: str
    description: str
    steps: int
    reference: Reference
    reference_spec: str
    x0: tuple | None
    seed: int
    controller: dict
    plant: dict
    spec: Spec

    def config(self, law: str) -> AutopilotConfig:
        """Return the controller of ``law`` with this scenario's options.

        A model file's design fills the design fields the scenario's ``controller`` does
        not set (:func:`~p15035_autopilot.control.autopilot.apply_model_design`).
        """
        return apply_model_design(AutopilotConfig.of(law=law, **self.controller),
                                  explicit=self.controller)

    def draw(self, runs: int, start: int = 0) -> PlantDraws:
        """Draw the plants of runs ``start`` .. ``start + runs - 1`` as arrays, from ``seed``.

        Run i's draws depend only on (seed, i) (see the module docstring), so any chunk of
        a study draws exactly the runs the whole study would.
        """
        if runs < 1:
            raise ScenarioError(f'runs >= 1 failed (runs = {runs})')
        if start < 0:
            raise ScenarioError(f'start >= 0 failed (start = {start})')
        fixed = {k: v for k, v in self.plant.items()
                 if not isinstance(v, Uniform) and k not in ('disturbances', 'fault')}
        drawn = [(k, v) for k in _PLANT_KEYS
                 if isinstance(v := self.plant.get(k), Uniform)]
        values = {}
        if drawn:
            u = draws.gather(lambda blk: draws.uniform(self.seed, blk, len(drawn)),
                             start, runs)
            values = {k: d.low + (d.high - d.low) * u[j] for j, (k, d) in enumerate(drawn)}
        specs, fault = self.plant.get('disturbances', ()), self.plant.get('fault')
        events = None
        if specs or fault is not None:
            events = tuple(dist.draw(specs, fault, np.random.default_rng((self.seed, i, 3)))
                           for i in range(start, start + runs))
        return PlantDraws(PlantOptions(**fixed, seed=self.seed), start, runs, values, events)

    def sample_plants(self, runs: int, start: int = 0) -> list[PlantOptions]:
        """Return the PlantOptions of runs ``start`` .. ``start + runs - 1`` (see :meth:`draw`)."""
        plants = self.draw(runs, start)
        return [plants.options(i) for i in range(runs)]

    def with_seed(self, seed: int) -> 'Scenario':
        """Return this scenario drawing from another seed (held-out or training draws)."""
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise ScenarioError(f'seed >= 0 (integer) failed (seed = {seed!r})')
        return replace(self, seed=seed)


def _number(where: str, v, *, positive: bool = False, nonneg: bool = False,
            infinite: bool = False) -> float:
    """Check a finite number (``infinite``: +inf allowed too, e.g. no rate limit)."""
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ScenarioError(f'{where}: expected a number, got {v!r}')
    try:
        v = float(v)
    except OverflowError:
        raise ScenarioError(f'{where}: {v} is too large') from None
    if not (math.isfinite(v) or infinite and v == math.inf):
        raise ScenarioError(f'{where}: must be finite, got {v}')
    if (positive and not v > 0) or (nonneg and not v >= 0):
        cond = '> 0' if positive else '>= 0'
        raise ScenarioError(f'{where} {cond} failed ({where} = {v})')
    return v


def _plant_value(key: str, v):
    where = f'plant.{key}'
    try:
        if key == 'disturbances':
            return dist.parse_profiles(v, where)
        if key == 'fault':
            return None if v is None else dist.parse_fault(v, where)
    except ValueError as exc:
        raise ScenarioError(str(exc)) from None
    positive = key in ('gain_scale', 'pole_scale', 'disturbance_period_s', 'rate_limit_deg_s')
    nonneg = key in ('noise_deg', 'dead_band_deg', 'measurement_delay_s',
                     'measurement_jitter_s')
    if key in ('model', 'turbulence', 'turbulence_channel'):
        if not isinstance(v, str):
            raise ScenarioError(f'{where}: expected a name, got {v!r}')
        return v
    if key == 'delay_steps':
        if isinstance(v, bool) or not isinstance(v, int) or v < 0:
            raise ScenarioError(f'{where}: expected an integer >= 0, got {v!r}')
        return v
    if isinstance(v, dict):
        if key not in _DRAWABLE:
            raise ScenarioError(f'{where}: cannot be drawn per run (only {_DRAWABLE})')
        if set(v) != {'uniform'} or not isinstance(v['uniform'], (list, tuple)) or len(
                v['uniform']) != 2:
            raise ScenarioError(f'{where}: a draw is written {{uniform: [low, high]}}, got {v!r}')
        low, high = (_number(where, x, positive=positive, nonneg=nonneg) for x in v['uniform'])
        if not low <= high:
            raise ScenarioError(f'{where}: uniform needs low <= high, got [{low}, {high}]')
        return Uniform(low, high)
    if key == 'rate_limit_deg_s' and v in ('inf', '.inf'):
        return math.inf
    return _number(where, v, positive=positive, nonneg=nonneg,
                   infinite=key == 'rate_limit_deg_s')


def _section(data: dict, key: str, allowed: tuple, source: str) -> dict:
    sec = data.get(key) or {}
    if not isinstance(sec, dict):
        raise ScenarioError(f'{source}: {key} must be a mapping')
    unknown = sorted(set(sec) - set(allowed))
    if unknown:
        raise ScenarioError(f'{source}: unknown {key} keys {unknown}; allowed: {list(allowed)}')
    return sec


def parse_scenario(data, source: str = '<scenario>') -> Scenario:
    """Validate a scenario mapping (as read from YAML)."""
    if not isinstance(data, dict):
        raise ScenarioError(f'{source}: a scenario is a YAML mapping')
    unknown = sorted(set(data) - set(TOP_KEYS))
    if unknown:
        raise ScenarioError(f'{source}: unknown keys {unknown}; allowed: {list(TOP_KEYS)}')
    name = data.get('name')
    if not isinstance(name, str) or not name:
        raise ScenarioError(f'{source}: name (a non-empty string) is required')
    steps = data.get('steps', 300)
    if isinstance(steps, bool) or not isinstance(steps, int) or not 2 <= steps <= MAX_STEPS:
        raise ScenarioError(f'{source}: steps must be an integer in [2, {MAX_STEPS}], '
                            f'got {steps!r}')
    ref_spec = str(data.get('reference', 'step:10'))
    try:
        reference = parse_reference(ref_spec)
    except ValueError as exc:
        raise ScenarioError(f'{source}: reference: {exc}') from None
    x0 = data.get('x0')
    if x0 is not None:
        if not isinstance(x0, (list, tuple)):
            raise ScenarioError(f'{source}: x0 must be a list of numbers')
        x0 = tuple(_number('x0', v) for v in x0)
    seed = data.get('seed', 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ScenarioError(f'{source}: seed must be an integer >= 0, got {seed!r}')
    try:
        check_names(data.get('controller') or {}, f'{source}: controller')
    except ValueError as exc:
        raise ScenarioError(str(exc)) from None
    controller = dict(_section(data, 'controller', _controller_keys(), source))
    known = parameter_declarations()
    for key, value in controller.items():
        if value in ('inf', '.inf') and known[key].kind == 'float':
            value = math.inf
        try:
            controller[key] = known[key].check(value)
        except ValueError as exc:
            raise ScenarioError(f'{source}: controller: {exc}') from None
    plant = {k: _plant_value(k, v) for k, v in
             _section(data, 'plant', _PLANT_KEYS, source).items()}
    plant.setdefault('model', controller.get('model', 'printed'))
    try:
        spec = Spec(**{k: _number(f'spec.{k}', v, positive=True) for k, v in
                       _section(data, 'spec', tuple(f.name for f in fields(Spec)),
                                source).items()})
    except ValueError as exc:
        raise ScenarioError(f'{source}: {exc}') from None
    scenario = Scenario(name, str(data.get('description', '')), steps, reference, ref_spec,
                        x0, seed, controller, plant, spec)
    # Build once: a controller or plant the core refuses is refused here, by name.
    try:
        config = scenario.config('dsmc')
        LateralAutopilot(config)
        if x0 is not None and len(x0) != 4:
            raise ValueError(f'x0 must have 4 entries, got {len(x0)}')
        nominal = {k: (v.low if isinstance(v, Uniform) else v) for k, v in plant.items()
                   if k not in ('disturbances', 'fault')}
        PlantOptions(**nominal).build(x0, config.tau_s)
        PlantOptions(**nominal).actuator(config.tau_s)
    except (TypeError, ValueError) as exc:
        raise ScenarioError(f'{source}: {exc}') from None
    return scenario


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario YAML file (ScenarioError on any problem)."""
    path = Path(path)
    try:
        if path.stat().st_size > MAX_FILE_BYTES:
            raise ScenarioError(f'{path}: larger than {MAX_FILE_BYTES} bytes: not a scenario')
        text = path.read_text()
    except OSError as exc:
        raise ScenarioError(f'cannot read scenario {path}: {exc.strerror}') from None
    except UnicodeDecodeError:
        raise ScenarioError(f'{path}: not a text file') from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ScenarioError(f'{path}: not valid YAML ({exc})') from None
    except RecursionError:
        raise ScenarioError(f'{path}: nested too deeply to be a scenario') from None
    return parse_scenario(data, str(path))

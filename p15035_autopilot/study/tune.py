"""One tuning procedure for every law: differential evolution on training draws.

Every law gets the same optimiser (``scipy.optimize.differential_evolution``, deferred
updating, Latin-hypercube start with the law's current parameters as one member, no
polishing), the same objective, the same evaluation budget and the same training draws
of one scenario: ``train_runs`` runs drawn with the training seed (the scenario's seed
unless told otherwise; the held-out evaluation uses another seed, e.g. ``montecarlo
--seed 4242``, so nothing is tuned on the draws it is judged on).

Objective (lower is better), computed over the training runs of a candidate::

    J = 100 (1 - success rate)                      maximise success first,
      + P95 of the RMS roll error [deg]             then minimise the tracking error,
      + 10 max(0, P95 TV of dD / 60 deg - 1)        subject to a chattering cap
      + 10 max(0, P95 max |dD| / 20 deg - 1)        and a peak-deflection cap.

One run of 300 more or less weighs 0.33 deg of P95 RMS error, so success comes first. A
design the core refuses (1 - q tau <= 0, a pole outside the unit circle, ...) scores
1e6. The search space of each law is :data:`SPACES` (a few physically meaningful
parameters; repeated poles are one parameter). The result is written as one ROS 2
parameter file per law (:mod:`p15035_autopilot.params.files`).
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from pathlib import Path
import time
from typing import Mapping, Sequence

import numpy as np

from ..control.autopilot import AutopilotConfig, law_class, LAWS, parameter_declarations
from ..control.estimators import KalmanParams
from ..model.declare import declarations
from ..sim.scenarios import Scenario
from ..system.files import atomic_write

SUCCESS_WEIGHT = 100.0
TV_CAP_DEG = 60.0
PEAK_CAP_DEG = 20.0
CAP_WEIGHT = 10.0
INVALID = 1e6
DEFAULT_TRAIN_RUNS = 300
DEFAULT_BUDGET = 200


@dataclass(frozen=True)
class Dim:
    """One search dimension: the parameter, its bounds and whether it is searched in log10.

    ``part`` 1 and 2 split a pole set: part 1 is its first searched pole, part 2 the
    others (0: one pole for the whole set).
    """

    name: str
    lo: float
    hi: float
    log: bool = False
    part: int = 0


def space(law: str) -> tuple[Dim, ...]:
    """Search space of ``law``, from the declarations of its parameters.

    Every declared parameter with a ``tune`` interval is searched; a law with
    ``tunes_estimator`` also searches the Kalman variances that have one, and a law with
    ``split_poles`` searches its sliding poles as two (p, p2, p2).
    """
    cls = law_class(law)
    decls = declarations(cls.Params)
    if getattr(cls, 'tunes_estimator', False):
        decls += declarations(KalmanParams)
    dims = []
    for d in decls:
        if d.tune is None:
            continue
        if d.kind == 'float[]' and getattr(cls, 'split_poles', False) and _repeated(d):
            dims += [Dim(d.name, *d.tune, d.tune_log, 1), Dim(d.name, *d.tune, d.tune_log, 2)]
        else:
            dims.append(Dim(d.name, *d.tune, d.tune_log))
    return tuple(dims)


class _Spaces(Mapping):
    """law -> search space, read from the registry each time (a law registered later too)."""

    def __getitem__(self, law):
        if law not in LAWS:
            raise KeyError(law)
        dims = space(law)
        if not dims:
            raise KeyError(law)
        return dims

    def __iter__(self):
        return (law for law in LAWS if space(law))

    def __len__(self):
        return sum(1 for _ in self)


SPACES: Mapping[str, tuple[Dim, ...]] = _Spaces()
"""Search space of each law (:func:`space`). A float[] parameter (a pole set) is one
repeated pole p: (p, p, p); a set whose declared default has a different first pole
keeps that one, (0.9044, r, r, r) (it cancels the roll zero, see
:class:`~p15035_autopilot.laws.mrsmc.MRSMCParams`). On an identified model with a heading
pole p0 (a model file from ``p15035 identify``) p0 stays the first pole of each set:
(p0, p, p) and (p0, r, r, r)."""


def _repeated(d) -> bool:
    return len(set(d.default)) == 1


_DECLARED: dict = {}


def _declared(name: str):
    # Read for every dimension of every candidate: kept per state of the law registry
    # (a law registered later gets a fresh table).
    key = tuple(LAWS.items())
    table = _DECLARED.get(key)
    if table is None:
        _DECLARED.clear()
        table = _DECLARED[key] = parameter_declarations()
    return table[name]


def changes_of(law: str, x: Sequence[float], heading: float | None = None) -> dict:
    """Return the AutopilotConfig changes of the point ``x`` of the law's search space.

    ``heading``: the heading pole p0 of an identified design model (see
    :func:`heading_of`); it stays the first pole of each pole set, as the design on such
    a model requires (:mod:`p15035_autopilot.study.design`, rule 1).
    """
    out = {}
    for dim, v in zip(space(law), x):
        v = float(10.0 ** v) if dim.log else float(v)
        d = _declared(dim.name)
        if d.kind != 'float[]':
            out[dim.name] = v
            continue
        size = len(d.default)
        if dim.part == 2:
            out[dim.name] = (out[dim.name][0],) + (v,) * (size - 1)
        elif heading is not None:
            out[dim.name] = (heading,) + (v,) * (size - 1)
        elif _repeated(d):
            out[dim.name] = (v,) * size
        else:
            out[dim.name] = (d.default[0],) + (v,) * (size - 1)
    return out


def heading_of(config: AutopilotConfig) -> float | None:
    """Heading pole of the config's design model if it is an identified one, else None."""
    from ..model.plant import MODELS
    if config.model in MODELS:
        return None
    from .design import heading_pole
    from ..model.plant import get_model
    return heading_pole(get_model(config.model))


def point_of(law: str, config: AutopilotConfig) -> np.ndarray:
    """Return the point of the law's search space nearest to ``config`` (clipped)."""
    x = []
    heading = heading_of(config) is not None
    values = config.values()
    for dim in space(law):
        d = _declared(dim.name)
        value = values[dim.name]
        if d.kind != 'float[]':
            v = float(value)
        elif dim.part == 2:
            v = float(np.mean(np.real(value[1:])))
        elif dim.part == 1 or (_repeated(d) and not heading):
            v = float(np.real(value[0 if not heading else 1]))
        else:
            v = float(np.mean(np.real(value[1:])))
        v = math.log10(max(v, dim.lo)) if dim.log else v    # 0 (off): the interval's end
        lo, hi = (math.log10(dim.lo), math.log10(dim.hi)) if dim.log else (dim.lo, dim.hi)
        x.append(min(max(v, lo), hi))
    return np.array(x)


def bounds_of(law: str) -> list[tuple[float, float]]:
    """Return the optimiser's bounds (log10 for the log dimensions)."""
    return [(math.log10(d.lo), math.log10(d.hi)) if d.log else (d.lo, d.hi)
            for d in space(law)]


def score(metrics: Mapping[str, np.ndarray]) -> dict:
    """Return the objective and its parts from per-run metrics of the training draws."""
    def p95(name):
        v = np.asarray(metrics[name], dtype=float)
        v = np.where(np.isnan(v), np.inf, v)
        return float(np.quantile(v, 0.95, method='inverted_cdf'))

    success = float(np.mean(metrics['success']))
    rms, tv, peak = (p95('rms_tracking_error_deg'), p95('total_variation_deg'),
                     p95('max_abs_dD_deg'))
    j = (SUCCESS_WEIGHT * (1.0 - success) + min(rms, 1e3)
         + CAP_WEIGHT * max(0.0, min(tv, 1e6) / TV_CAP_DEG - 1.0)
         + CAP_WEIGHT * max(0.0, min(peak, 1e6) / PEAK_CAP_DEG - 1.0))
    return {'objective': j, 'success_rate': success, 'p95_rms_tracking_error_deg': rms,
            'p95_total_variation_deg': tv, 'p95_max_abs_dD_deg': peak}


class Objective:
    """J of a point of one law's search space on the training draws (picklable).

    A candidate changes only its law's parameters (and, for the Kalman-based laws, the
    filter's variances): the scenario's configuration is validated whole once, and each
    candidate builds and validates only its law (and the filter when its variances
    change), not every law and filter of the registry.
    """

    def __init__(self, scenario: Scenario, law: str, train_runs: int):
        self.scenario, self.law, self.train_runs = scenario, law, train_runs
        self._plants = None
        self._base = None
        self._estimators: dict = {}

    def __getstate__(self) -> dict:
        # The training plants are rebuilt where the objective runs (a Dask worker).
        return {**self.__dict__, '_plants': None, '_estimators': {}}

    def _parts(self, config: AutopilotConfig) -> tuple:
        """Return (estimator, law, mixer) of a candidate; ValueError if refused."""
        from ..control.autopilot import design_law, LateralAutopilot
        from ..control.estimators import make_estimator
        from ..control.mixer import ElevonMixer
        from ..model.plant import get_model
        if not self._estimators:
            LateralAutopilot(self.scenario.config(self.law))    # the base, whole, once
        model = get_model(config.model)
        law = design_law(config, model)
        key = (config.estimator, config.kalman)
        if key not in self._estimators:
            self._estimators[key] = make_estimator(config.estimator, model, config.kalman)
        return (self._estimators[key], law,
                ElevonMixer(config.mixer.elevon_limit_deg, config.mixer.trim_deg))

    def details(self, x) -> dict:
        from .montecarlo import BATCH_ALIGN, batch_plants, law_metrics
        if self._base is None:                  # the scenario's configuration, once
            base = self.scenario.config(self.law)
            self._base = base, heading_of(base)
        base, heading = self._base
        try:
            config = base.with_changes(**changes_of(self.law, x, heading))
        except ValueError:
            return {'objective': INVALID}
        if self._plants is None:
            # Built once: every candidate flies the same training plants.
            padded = -(-self.train_runs // BATCH_ALIGN) * BATCH_ALIGN
            self._plants = batch_plants(self.scenario, self.scenario.draw(padded),
                                        config.tau_s)
        try:
            parts = self._parts(config)
        except ValueError:
            return {'objective': INVALID}
        m = law_metrics(config, self.scenario, self._plants, parts)
        return score({k: v[:self.train_runs] for k, v in m.items()})

    def __call__(self, x) -> float:
        return self.details(x)['objective']


def _de_shape(dims: int, budget: int) -> tuple[int, int]:
    """(popsize multiplier, maxiter) with popsize * dims * (maxiter + 1) <= budget."""
    popsize = max(2, min(15, budget // (dims * 8)))
    maxiter = max(0, budget // (popsize * dims) - 1)
    return popsize, maxiter


def tune_law(scenario: Scenario, law: str, *, budget: int = DEFAULT_BUDGET,
             train_runs: int = DEFAULT_TRAIN_RUNS, client=None, objective=None,
             start: Mapping | None = None, jobs: int = 1) -> dict:
    """Tune one law; return its parameters, objective parts, evaluations and wall time.

    ``objective``: another objective of the same shape (``details(x)`` and a call), e.g.
    the battery's (:mod:`p15035_autopilot.study.battery_tune`); the optimiser, its
    budget and its seed are this procedure's whatever the objective. ``start``: config
    changes of the starting member (e.g. a shipped tuned set; default: the scenario's).
    ``jobs`` > 1 (and no client): each generation's candidates are evaluated on that many
    local processes (:class:`~p15035_autopilot.study.local_pool.ObjectivePool`); the
    objective values, so the result, are the same.
    """
    from scipy.optimize import differential_evolution
    if law not in SPACES:
        raise ValueError(f'law {law!r} has no search space; tunable: {sorted(SPACES)}')
    if budget < 2 * len(SPACES[law]):
        raise ValueError(f'budget >= {2 * len(SPACES[law])} failed for {law} '
                         f'(budget = {budget})')
    objective = objective or Objective(scenario, law, train_runs)
    dims = len(SPACES[law])
    popsize, maxiter = _de_shape(dims, budget)
    workers = 1
    if client is not None:
        remote = client.scatter(objective, broadcast=True)

        def workers(func, points):  # noqa: F811 - map-like for scipy, on Dask
            futures = client.map(lambda o, x: o(x), [remote] * len(points), list(points),
                                 pure=False)
            return client.gather(futures)
    t0 = time.perf_counter()
    x0 = point_of(law, scenario.config(law).with_changes(**(start or {})))
    heading = heading_of(scenario.config(law))
    pool = None
    if client is None and jobs > 1:
        from .local_pool import ObjectivePool
        pool = workers = ObjectivePool(objective, jobs)  # noqa: F811 - map-like for scipy
    try:
        result = differential_evolution(objective, bounds_of(law), popsize=popsize,
                                        maxiter=maxiter, init='latinhypercube', x0=x0,
                                        polish=False, updating='deferred', workers=workers,
                                        rng=np.random.default_rng(scenario.seed), tol=0.0,
                                        atol=0.0)
    finally:
        if pool is not None:
            pool.__exit__(None, None, None)
    seconds = time.perf_counter() - t0
    best = objective.details(result.x)
    default = objective.details(x0)
    return {'law': law, 'changes': changes_of(law, result.x, heading), 'training': best,
            'start': {'changes': changes_of(law, x0, heading), 'training': default},
            'evaluations': int(result.nfev), 'budget': budget, 'popsize': popsize,
            'generations': int(result.nit), 'seconds': round(seconds, 2)}


def tune(scenario: Scenario, laws: Sequence[str], out_dir: str | Path, *,
         budget: int = DEFAULT_BUDGET, train_runs: int = DEFAULT_TRAIN_RUNS, client=None,
         scenario_path: str = '', jobs: int = 1) -> dict:
    """Tune every law of ``laws`` and write ``out_dir/LAW.yaml`` and ``out_dir/tune.json``."""
    import json

    from ..params.files import to_yaml
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    report = {'scenario': scenario.name, 'scenario_file': scenario_path,
              'training_seed': scenario.seed, 'train_runs': train_runs, 'budget': budget,
              'objective': (f'{SUCCESS_WEIGHT:g} (1 - success) + P95 RMS error [deg] + '
                            f'{CAP_WEIGHT:g} max(0, P95 TV dD / {TV_CAP_DEG:g} - 1) + '
                            f'{CAP_WEIGHT:g} max(0, P95 max|dD| / {PEAK_CAP_DEG:g} - 1)'),
              'laws': {}}
    t0 = time.perf_counter()
    for law in laws:
        r = tune_law(scenario, law, budget=budget, train_runs=train_runs, client=client,
                     jobs=jobs)
        t = r['training']
        header = (f'Tuned by p15035 tune --scenario {scenario_path or scenario.name} '
                  f'--budget {budget} (differential evolution, {r["evaluations"]} '
                  f'evaluations)\non {train_runs} training runs, seed {scenario.seed}. '
                  f'Objective J = {report["objective"]}\n'
                  f'Training: J {t["objective"]:.4g}, success {t["success_rate"]:.1%}, '
                  f'P95 RMS {t["p95_rms_tracking_error_deg"]:.4g} deg, P95 TV '
                  f'{t["p95_total_variation_deg"]:.4g} deg, P95 max|dD| '
                  f'{t["p95_max_abs_dD_deg"]:.4g} deg.\n'
                  f'Load: p15035 simulate/montecarlo --params FILE; controller node: '
                  f'--ros-args --params-file FILE.')
        path = out_dir / f'{law}.yaml'
        atomic_write(path, to_yaml(law, r['changes'], header))
        r['file'] = str(path)
        r['changes'] = {k: (list(v) if isinstance(v, tuple) else v)
                        for k, v in r['changes'].items()}
        r['start']['changes'] = {k: (list(v) if isinstance(v, tuple) else v)
                                 for k, v in r['start']['changes'].items()}
        report['laws'][law] = r
    report['seconds'] = round(time.perf_counter() - t0, 2)
    atomic_write(out_dir / 'tune.json', json.dumps(report, indent=2) + '\n')
    return report

"""``p15035 tune --battery``: the one tuning procedure on the mixture of training families.

Every law is tuned by :func:`p15035_autopilot.study.tune.tune_law` (the same optimiser,
budget, start and seed as for a single scenario) on one objective over the battery's
training families (held-out families are never simulated here). Per training family f,
from ``train_runs`` runs drawn with the battery's seed (family i: seed * 100 + i)::

    J_f = 100 (1 - success at the first band)        [points]
        + 20 P95 RMS error after settling [deg]      (0.05 deg = 1 point of success)
        + 10 max(0, P95 TV of dD / 60 deg - 1)       (chattering cap)
        + 10 max(0, P95 max |dD| / 20 deg - 1)       (peak-deflection cap)

    J = mean of J_f over the training families       (equal weights)

Families in which no law succeeds still rank candidates through the RMS term. Validation:
the tuned and the starting parameters are scored again on other draws of the training
families (``validation_seed``), reported beside the training figures.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
import time
from typing import Sequence

import numpy as np

from .battery import Battery, family_metrics, FamilyDraws, p95
from .tune import (CAP_WEIGHT, changes_of, heading_of, INVALID, PEAK_CAP_DEG, SPACES,
                   SUCCESS_WEIGHT, tune_law, TV_CAP_DEG)
from ..sim.event_metrics import success_key

RMS_WEIGHT = 20.0
DEFAULT_TRAIN_RUNS = 48
DEFAULT_VALIDATION_SEED = 777
OBJECTIVE_TEXT = (f'mean over training families of {SUCCESS_WEIGHT:g} (1 - success) + '
                  f'{RMS_WEIGHT:g} P95 RMS after settling [deg] + {CAP_WEIGHT:g} max(0, P95 '
                  f'TV / {TV_CAP_DEG:g} deg - 1) + {CAP_WEIGHT:g} max(0, P95 max|dD| / '
                  f'{PEAK_CAP_DEG:g} deg - 1), equal weights')


def family_score(m, band: float) -> dict:
    """J_f and its parts from one family's per-run metrics."""
    success = float(np.mean(m[success_key(band)]))
    rms, tv, peak = (p95(m['rms_after_settling_deg']), p95(m['total_variation_deg']),
                     p95(m['peak_abs_dD_deg']))
    j = (SUCCESS_WEIGHT * (1.0 - success) + RMS_WEIGHT * min(rms, 1e3)
         + CAP_WEIGHT * max(0.0, min(tv, 1e6) / TV_CAP_DEG - 1.0)
         + CAP_WEIGHT * max(0.0, min(peak, 1e6) / PEAK_CAP_DEG - 1.0))
    return {'objective': j, 'success_rate': success, 'p95_rms_after_settling_deg': rms,
            'p95_total_variation_deg': tv, 'p95_max_abs_dD_deg': peak}


class BatteryObjective:
    """J of a point of one law's search space on the training families (picklable)."""

    def __init__(self, battery: Battery, law: str, train_runs: int):
        self.battery, self.law, self.train_runs = battery, law, train_runs
        self.families = battery.split('training')
        self._draws = None

    def __getstate__(self) -> dict:
        return {**self.__dict__, '_draws': None}

    def config(self, x):
        """Return the candidate's AutopilotConfig."""
        base = self.families[0].scenario.config(self.law)
        return base.with_changes(**changes_of(self.law, x, heading_of(base)))

    def details(self, x) -> dict:
        from ..control.autopilot import LateralAutopilot
        config = self.config(x)
        if self._draws is None:
            self._draws = [FamilyDraws(f, self.train_runs, config.tau_s)
                           for f in self.families]
        try:
            LateralAutopilot(config)
        except ValueError:
            return {'objective': INVALID}
        band = self.battery.bands_deg[0]
        per = {f.name: family_score(family_metrics(config, f, d, self.battery), band)
               for f, d in zip(self.families, self._draws)}
        j = float(np.mean([v['objective'] for v in per.values()]))
        return {'objective': j if math.isfinite(j) else INVALID,
                'success_rate': float(np.mean([v['success_rate'] for v in per.values()])),
                'families': per}

    def __call__(self, x) -> float:
        return self.details(x)['objective']


def tune_battery(battery: Battery, laws: Sequence[str], out_dir: str | Path, *,
                 budget: int, train_runs: int = DEFAULT_TRAIN_RUNS,
                 validation_seed: int = DEFAULT_VALIDATION_SEED, battery_path: str = '',
                 start: dict | None = None, client=None, progress=None) -> dict:
    """Tune every law on the battery; write ``out_dir/LAW.yaml`` and ``out_dir/tune.json``.

    ``start``: law -> config changes of the optimiser's starting member (the shipped sets
    of another study, for every law alike; a law without one starts from its defaults).
    """
    from ..params.files import to_yaml
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    scenario = battery.split('training')[0].scenario
    validation = battery.with_seed(validation_seed)
    report = {'battery': battery.name, 'battery_file': battery_path,
              'training_seed': battery.seed, 'validation_seed': validation_seed,
              'training_families': [f.name for f in battery.split('training')],
              'train_runs_per_family': train_runs, 'budget': budget,
              'start': sorted(start or {}),
              'objective': OBJECTIVE_TEXT, 'laws': {}}
    t0 = time.perf_counter()
    for law in laws:
        if law not in SPACES:
            raise ValueError(f'law {law!r} has no search space; tunable: {sorted(SPACES)}')
        objective = BatteryObjective(battery, law, train_runs)
        r = tune_law(scenario, law, budget=budget, train_runs=train_runs, client=client,
                     objective=objective, start=(start or {}).get(law))
        check = BatteryObjective(validation, law, train_runs)
        best_x = _point(law, r['changes'], objective)
        r['validation'] = _brief(check.details(best_x))
        r['start']['validation'] = _brief(check.details(_point(law, r['start']['changes'],
                                                               objective)))
        r['training'] = _brief(r['training'])
        r['start']['training'] = _brief(r['start']['training'])
        t, v = r['training'], r['validation']
        header = (f'Tuned by p15035 tune --battery {battery_path or battery.name} --budget '
                  f'{budget} (differential evolution, {r["evaluations"]} evaluations)\n'
                  f'on {train_runs} runs of each training family, seed {battery.seed}. '
                  f'Objective J = {OBJECTIVE_TEXT}.\n'
                  f'Training: J {t["objective"]:.4g}, mean success {t["success_rate"]:.1%}; '
                  f'validation (seed {validation_seed}): J {v["objective"]:.4g}, mean success '
                  f'{v["success_rate"]:.1%}.\nLoad: p15035 study --battery FILE --params DIR; '
                  f'controller node: --ros-args --params-file FILE.')
        path = out_dir / f'{law}.yaml'
        tmp = path.with_name(path.name + '.tmp')
        tmp.write_text(to_yaml(law, r['changes'], header))
        tmp.replace(path)
        r['file'] = str(path)
        for entry in (r, r['start']):
            entry['changes'] = {k: (list(v) if isinstance(v, tuple) else v)
                                for k, v in entry['changes'].items()}
        report['laws'][law] = r
        if progress is not None:
            progress(law, r)
    report['seconds'] = round(time.perf_counter() - t0, 2)
    path = out_dir / 'tune.json'
    tmp = path.with_name('tune.json.tmp')
    tmp.write_text(json.dumps(report, indent=2) + '\n')
    tmp.replace(path)
    return report


def _point(law, changes, objective):
    from .tune import point_of
    base = objective.families[0].scenario.config(law)
    return point_of(law, base.with_changes(**changes))


def _brief(details: dict) -> dict:
    out = {'objective': details['objective'], 'success_rate': details.get('success_rate')}
    if 'families' in details:
        out['families'] = {k: {'objective': round(v['objective'], 4),
                               'success_rate': v['success_rate'],
                               'p95_rms_after_settling_deg': round(
                                   v['p95_rms_after_settling_deg'], 5),
                               'p95_total_variation_deg': round(
                                   v['p95_total_variation_deg'], 3)}
                           for k, v in details['families'].items()}
    return out

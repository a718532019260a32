"""``p15035 tune --battery``: the one tuning procedure on the mixture of training families.

Every law is tuned by :func:`p15035_autopilot.study.tune.tune_law` (the same optimiser,
budget, start and seed as for a single scenario) on one objective over the battery's
training families (held-out families are never simulated here), from ``train_runs`` runs
of each family drawn with the battery's seed (family i: seed * 100 + i). Two objectives,
the same for every law tuned; ``objective='mean'`` is the shipped sets' (config/tuned/
battery), per training family f::

    J_f = 100 (1 - success at the first band)        [points]
        + 20 P95 RMS error after settling [deg]      (0.05 deg = 1 point of success)
        + 10 max(0, P95 TV of dD / 60 deg - 1)       (chattering cap)
        + 10 max(0, P95 max |dD| / 20 deg - 1)       (peak-deflection cap)

    J = mean of J_f over the training families       (equal weights)

``objective='regret'`` (config/tuned/battery_regret; tried and not adopted: on the
held-out families its sets' recommendation had a larger worst-case regret, docs/study.md
"Tuning") takes a candidate's loss as its regret against a fixed reference, in the units
the study's recommendation rule judges regret in (3 points of success, 15 % of P95 RMS)::

    l_f = 100 (s*_f - s_f) / 3          if s*_f >= 50 %  (else judged on RMS alone)
        + 100 ln(rms_f / rms*_f) / 15                    (P95 RMS after settling)
        + (10 max(0, P95 TV of dD / 60 deg - 1)          (chattering cap)
           + 10 max(0, P95 max |dD| / 20 deg - 1)) / 3   (peak-deflection cap)

    J = mean_f l_f + T ln sum_f exp(l_f / T),   T = 1    (mean + soft worst case)

s_f is the success rate at the battery's first band; (s*_f, rms*_f) are the best success
and the smallest P95 RMS that the reference sets (every registered law's starting set:
``--start DIR``, or its defaults) reach on the same draws, computed once before tuning
and the same for every law tuned. Why: "one law for every condition" is a minimax-regret
design goal; the plain mean of a cost per family ranks candidates by the families with
the largest absolute costs (the ones no law passes) and lets a law buy points there
with a loss of the same size where another law is nearly perfect. The soft maximum
(log-sum-exp) weighs the worst family most while every family still moves the gradient;
the mean keeps the rest from being ignored. Validation: the tuned and the starting
parameters are scored again on other draws of the training families
(``validation_seed``, references recomputed on those draws), reported beside the
training figures.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
import time
from typing import Sequence

import numpy as np

from .battery import (Battery, family_metrics, FamilyDraws, JUDGE_ON_SUCCESS_FROM, p95,
                      RMS_TOLERANCE_PCT, SUCCESS_TOLERANCE_PTS)
from .tune import (CAP_WEIGHT, changes_of, heading_of, INVALID, PEAK_CAP_DEG, SPACES,
                   SUCCESS_WEIGHT, tune_law, TV_CAP_DEG)
from ..sim.event_metrics import success_key

DEFAULT_TRAIN_RUNS = 64
DEFAULT_VALIDATION_SEED = 777
TEMPERATURE = 1.0
RMS_FLOOR_DEG = 1e-6
RMS_CEILING_DEG = 1e3
OBJECTIVE_TEXT = (
    f'J = mean_f l_f + T ln sum_f exp(l_f / T), T = {TEMPERATURE:g}, over the training '
    f'families, with l_f = {SUCCESS_WEIGHT:g} (s*_f - s_f) / {SUCCESS_TOLERANCE_PTS:g} '
    f'(if s*_f >= {JUDGE_ON_SUCCESS_FROM:.0%}) + 100 ln(P95 RMS_f / RMS*_f) / '
    f'{RMS_TOLERANCE_PCT:g} + ({CAP_WEIGHT:g} max(0, P95 TV / {TV_CAP_DEG:g} deg - 1) + '
    f'{CAP_WEIGHT:g} max(0, P95 max|dD| / {PEAK_CAP_DEG:g} deg - 1)) / '
    f'{SUCCESS_TOLERANCE_PTS:g}; s*_f, RMS*_f: the best success and P95 RMS of every '
    'law starting set on the same draws')


OBJECTIVES = ('mean', 'regret')
RMS_WEIGHT = 20.0
MEAN_OBJECTIVE_TEXT = (f'mean over training families of {SUCCESS_WEIGHT:g} (1 - success) + '
                       f'{RMS_WEIGHT:g} P95 RMS after settling [deg] + {CAP_WEIGHT:g} '
                       f'max(0, P95 TV / {TV_CAP_DEG:g} deg - 1) + {CAP_WEIGHT:g} max(0, '
                       f'P95 max|dD| / {PEAK_CAP_DEG:g} deg - 1), equal weights')


def family_score(figures: dict) -> float:
    """J_f of the mean objective (module docstring) from one family's figures."""
    return (SUCCESS_WEIGHT * (1.0 - figures['success_rate'])
            + RMS_WEIGHT * min(figures['p95_rms_after_settling_deg'], 1e3)
            + CAP_WEIGHT * max(0.0, min(figures['p95_total_variation_deg'], 1e6)
                               / TV_CAP_DEG - 1.0)
            + CAP_WEIGHT * max(0.0, min(figures['p95_max_abs_dD_deg'], 1e6)
                               / PEAK_CAP_DEG - 1.0))


def family_figures(m, band: float) -> dict:
    """Success, P95 RMS, P95 TV and P95 max |dD| from one family's per-run metrics."""
    return {'success_rate': float(np.mean(m[success_key(band)])),
            'p95_rms_after_settling_deg': p95(m['rms_after_settling_deg']),
            'p95_total_variation_deg': p95(m['total_variation_deg']),
            'p95_max_abs_dD_deg': p95(m['peak_abs_dD_deg'])}


def family_loss(figures: dict, reference: dict) -> float:
    """l_f of the module docstring: regret against ``reference`` in tolerance units."""
    best_success, best_rms = reference['success_rate'], reference['p95_rms_after_settling_deg']
    loss = 0.0
    if best_success >= JUDGE_ON_SUCCESS_FROM:
        loss += (SUCCESS_WEIGHT * (best_success - figures['success_rate'])
                 / SUCCESS_TOLERANCE_PTS)
    rms = min(max(figures['p95_rms_after_settling_deg'], RMS_FLOOR_DEG), RMS_CEILING_DEG)
    best_rms = min(max(best_rms, RMS_FLOOR_DEG), RMS_CEILING_DEG)
    loss += 100.0 * math.log(rms / best_rms) / RMS_TOLERANCE_PCT
    tv, peak = figures['p95_total_variation_deg'], figures['p95_max_abs_dD_deg']
    loss += (CAP_WEIGHT * max(0.0, min(tv, 1e6) / TV_CAP_DEG - 1.0)
             + CAP_WEIGHT * max(0.0, min(peak, 1e6) / PEAK_CAP_DEG - 1.0)
             ) / SUCCESS_TOLERANCE_PTS
    return loss


def combine(losses) -> float:
    """J = mean + soft maximum (log-sum-exp at temperature T) of the family losses."""
    v = np.asarray(list(losses), dtype=float) / TEMPERATURE
    top = float(np.max(v))
    soft = TEMPERATURE * (top + math.log(float(np.sum(np.exp(v - top)))))
    return float(np.mean(v)) * TEMPERATURE + soft


def best_figures(per_law: dict) -> dict:
    """Per family: the best success and the smallest P95 RMS over the laws' figures."""
    out = {}
    for figures in per_law.values():
        for fam, f in figures.items():
            ref = out.setdefault(fam, {'success_rate': 0.0,
                                       'p95_rms_after_settling_deg': math.inf})
            ref['success_rate'] = max(ref['success_rate'], f['success_rate'])
            ref['p95_rms_after_settling_deg'] = min(ref['p95_rms_after_settling_deg'],
                                                    f['p95_rms_after_settling_deg'])
    return out


class BatteryObjective:
    """J of a point of one law's search space on the training families (picklable)."""

    def __init__(self, battery: Battery, law: str, train_runs: int,
                 reference: dict | None = None, objective: str = 'mean'):
        if objective not in OBJECTIVES:
            raise ValueError(f'objective {objective!r}: one of {", ".join(OBJECTIVES)}')
        self.battery, self.law, self.train_runs = battery, law, train_runs
        self.families = battery.split('training')
        self.reference, self.objective = reference, objective
        self._draws = None

    def __getstate__(self) -> dict:
        return {**self.__dict__, '_draws': None}

    def config(self, x):
        """Return the candidate's AutopilotConfig."""
        base = self.families[0].scenario.config(self.law)
        return base.with_changes(**changes_of(self.law, x, heading_of(base)))

    def figures(self, config) -> dict:
        """Per training family: the figures of ``config`` on this objective's draws."""
        if self._draws is None:
            self._draws = [FamilyDraws(f, self.train_runs, config.tau_s)
                           for f in self.families]
        band = self.battery.bands_deg[0]
        return {f.name: family_figures(family_metrics(config, f, d, self.battery), band)
                for f, d in zip(self.families, self._draws)}

    def details(self, x) -> dict:
        from ..control.autopilot import LateralAutopilot
        if self.objective == 'regret' and self.reference is None:
            raise ValueError('the regret objective needs its reference figures')
        try:
            config = self.config(x)
            LateralAutopilot(config)
        except ValueError:
            return {'objective': INVALID}
        per = self.figures(config)
        for name, f in per.items():
            f['objective'] = (family_score(f) if self.objective == 'mean'
                              else family_loss(f, self.reference[name]))
        losses = [v['objective'] for v in per.values()]
        j = float(np.mean(losses)) if self.objective == 'mean' else combine(losses)
        return {'objective': j if math.isfinite(j) else INVALID,
                'success_rate': float(np.mean([v['success_rate'] for v in per.values()])),
                'families': per}

    def __call__(self, x) -> float:
        return self.details(x)['objective']


def reference_figures(battery: Battery, train_runs: int, reference: dict) -> dict:
    """Per training family, the best figures of the reference sets (law -> changes)."""
    from ..control.autopilot import LAWS
    scenario = battery.split('training')[0].scenario
    probe = BatteryObjective(battery, next(iter(LAWS)), train_runs)
    per_law = {}
    for law in LAWS:
        config = scenario.config(law).with_changes(**reference.get(law, {}))
        per_law[law] = probe.figures(config)
    return best_figures(per_law)


def tune_battery(battery: Battery, laws: Sequence[str], out_dir: str | Path, *,
                 budget: int, train_runs: int = DEFAULT_TRAIN_RUNS,
                 validation_seed: int = DEFAULT_VALIDATION_SEED, battery_path: str = '',
                 start: dict | None = None, reference: dict | None = None, client=None,
                 progress=None, objective: str = 'mean') -> dict:
    """Tune every law on the battery; write ``out_dir/LAW.yaml`` and ``out_dir/tune.json``.

    ``start``: law -> config changes of the optimiser's starting member (the shipped sets
    of another study, for every law alike; a law without one starts from its defaults).
    ``reference``: law -> changes of the reference sets of the regret objective
    (default ``start``); every registered law is a reference, with its defaults when not
    given. ``objective``: ``'mean'`` or ``'regret'`` (module docstring).
    """
    from ..params.files import to_yaml
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    scenario = battery.split('training')[0].scenario
    validation = battery.with_seed(validation_seed)
    if objective not in OBJECTIVES:
        raise ValueError(f'objective {objective!r}: one of {", ".join(OBJECTIVES)}')
    reference = dict(start or {}) if reference is None else reference
    ref_train = ref_check = None
    if objective == 'regret':
        ref_train = reference_figures(battery, train_runs, reference)
        ref_check = reference_figures(validation, train_runs, reference)
    text = MEAN_OBJECTIVE_TEXT if objective == 'mean' else OBJECTIVE_TEXT
    report = {'battery': battery.name, 'battery_file': battery_path,
              'training_seed': battery.seed, 'validation_seed': validation_seed,
              'training_families': [f.name for f in battery.split('training')],
              'train_runs_per_family': train_runs, 'budget': budget,
              'start': sorted(start or {}),
              'objective_name': objective, 'objective': text, 'laws': {}}
    if objective == 'regret':
        report['reference_laws'] = sorted(reference)
        report['reference'] = {'training': _clean(ref_train),
                               'validation': _clean(ref_check)}
    t0 = time.perf_counter()
    for law in laws:
        if law not in SPACES:
            raise ValueError(f'law {law!r} has no search space; tunable: {sorted(SPACES)}')
        objective_ = BatteryObjective(battery, law, train_runs, ref_train, objective)
        r = tune_law(scenario, law, budget=budget, train_runs=train_runs, client=client,
                     objective=objective_, start=(start or {}).get(law))
        check = BatteryObjective(validation, law, train_runs, ref_check, objective)
        best_x = _point(law, r['changes'], objective_)
        r['validation'] = _brief(check.details(best_x))
        r['start']['validation'] = _brief(check.details(_point(law, r['start']['changes'],
                                                               objective_)))
        r['training'] = _brief(r['training'])
        r['start']['training'] = _brief(r['start']['training'])
        t, v = r['training'], r['validation']
        header = (f'Tuned by p15035 tune --battery {battery_path or battery.name} --budget '
                  f'{budget} (differential evolution, {r["evaluations"]} evaluations)\n'
                  f'on {train_runs} runs of each training family, seed {battery.seed}. '
                  f'Objective {text}.\n'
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


def _clean(ref: dict) -> dict:
    return {f: {k: round(v, 6) for k, v in r.items()} for f, r in ref.items()}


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

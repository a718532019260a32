"""A battery of condition families: every law on every family, regret, one recommendation.

A battery file (``config/scenarios/battery.yaml``) lists families, each a scenario
(:mod:`p15035_autopilot.sim.scenarios`) written as the file's ``base`` merged with the
family's own keys, and declares each family ``training`` (the tuner sees it) or
``held-out`` (only evaluated). Family i draws from ``seed * 100 + i``. Every law flies
the same draws of a family (common random numbers).

Per family and law (metrics per run: :mod:`p15035_autopilot.sim.event_metrics`):

- success at each band (|phi - r| <= b from ``settle_s`` to the end, bounded) with its
  95 % Wilson interval;
- P95 of the RMS error after settling, P95 of the total variation of dD, P95 peak |dD|,
  P95 peak error after settling, median and P95 recovery time, mean saturation time;
- regret against the best law of the family: success regret = best success - this
  law's [points, first band], RMS regret = 100 (P95 RMS / best P95 RMS - 1) [%]. Where
  the best law's success is below 50 % the family is judged on P95 RMS alone (its
  success regret is reported but not counted).

Recommendation: the law with the smallest worst-case regret over the held-out families,
worst case = max over the families, the two regrets combined as max(success regret /
3 points, RMS regret / 15 %) (each in units of the issue's tolerance for it, so neither
dominates by its scale). Ties go to the smaller worst-case RMS regret.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from pathlib import Path
import time
from typing import Mapping, Sequence

import numpy as np
import yaml

from ..control.autopilot import AutopilotConfig
from ..model.disturbances import events as profile_events
from ..sim.event_metrics import event_metrics, success_key
from ..sim.scenarios import parse_scenario, Scenario, ScenarioError

SPLITS = ('training', 'held-out')
SUCCESS_TOLERANCE_PTS = 3.0
RMS_TOLERANCE_PCT = 15.0
JUDGE_ON_SUCCESS_FROM = 0.5
"""A family whose best law succeeds less often than this is judged on P95 RMS alone."""
BATCH_ALIGN = 8


@dataclass(frozen=True)
class Family:
    """One family of a battery: its scenario and split."""

    name: str
    split: str
    scenario: Scenario


@dataclass(frozen=True)
class Battery:
    """A validated battery file (see the module docstring)."""

    name: str
    description: str
    seed: int
    settle_s: float
    bands_deg: tuple
    families: tuple

    def with_seed(self, seed: int) -> 'Battery':
        """Return the battery drawing every family from ``seed`` (family i: seed*100 + i)."""
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise ScenarioError(f'seed >= 0 (integer) failed (seed = {seed!r})')
        fams = tuple(Family(f.name, f.split, f.scenario.with_seed(seed * 100 + i))
                     for i, f in enumerate(self.families))
        return Battery(self.name, self.description, seed, self.settle_s, self.bands_deg,
                       fams)

    def split(self, split: str) -> tuple:
        """Families of one split."""
        return tuple(f for f in self.families if f.split == split)


def _merge(base: dict, own: dict) -> dict:
    out = dict(base)
    for k, v in own.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = {**out[k], **v}
        else:
            out[k] = v
    return out


def parse_battery(data, source: str = '<battery>') -> Battery:
    """Validate a battery mapping (ScenarioError naming the problem)."""
    if not isinstance(data, dict):
        raise ScenarioError(f'{source}: a battery is a YAML mapping')
    allowed = {'name', 'description', 'seed', 'settle_s', 'bands_deg', 'base', 'families'}
    unknown = sorted(set(data) - allowed)
    if unknown:
        raise ScenarioError(f'{source}: unknown keys {unknown}; allowed: {sorted(allowed)}')
    seed = data.get('seed', 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ScenarioError(f'{source}: seed must be an integer >= 0, got {seed!r}')
    settle = data.get('settle_s', 10.0)
    if isinstance(settle, bool) or not isinstance(settle, (int, float)) or not settle >= 0:
        raise ScenarioError(f'{source}: settle_s must be a number >= 0, got {settle!r}')
    bands = data.get('bands_deg', [0.5, 1.0])
    if (not isinstance(bands, list) or not bands
            or not all(isinstance(b, (int, float)) and b > 0 for b in bands)):
        raise ScenarioError(f'{source}: bands_deg must be a list of numbers > 0')
    base = data.get('base') or {}
    if not isinstance(base, dict):
        raise ScenarioError(f'{source}: base must be a mapping')
    entries = data.get('families')
    if not isinstance(entries, list) or not entries:
        raise ScenarioError(f'{source}: families must be a non-empty list')
    families, names = [], set()
    for i, entry in enumerate(entries):
        if not isinstance(entry, dict) or not isinstance(entry.get('name'), str):
            raise ScenarioError(f'{source}: families[{i}] needs a name')
        name = entry['name']
        if name in names:
            raise ScenarioError(f'{source}: family {name!r} is listed twice')
        names.add(name)
        split = entry.get('split')
        if split not in SPLITS:
            raise ScenarioError(f'{source}: family {name}: split must be one of {SPLITS}, '
                                f'got {split!r}')
        own = {k: v for k, v in entry.items() if k != 'split'}
        scenario = parse_scenario({**_merge(base, own), 'seed': seed * 100 + i},
                                  f'{source}: family {name}')
        if scenario.steps * scenario.config('dsmc').tau_s <= settle:
            raise ScenarioError(f'{source}: family {name}: the run ends before settle_s')
        families.append(Family(name, split, scenario))
    if not any(f.split == 'training' for f in families) or not any(
            f.split == 'held-out' for f in families):
        raise ScenarioError(f'{source}: a battery needs training and held-out families')
    return Battery(str(data.get('name', 'battery')), str(data.get('description', '')),
                   seed, float(settle), tuple(float(b) for b in bands), tuple(families))


def load_battery(path: str | Path) -> Battery:
    """Read and validate a battery YAML file (ScenarioError on any problem)."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ScenarioError(f'cannot read battery {path}: {exc.strerror}') from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ScenarioError(f'{path}: not valid YAML ({exc})') from None
    return parse_battery(data, str(path))


# --- simulation ---------------------------------------------------------------------------

class FamilyDraws:
    """The drawn plants of one family's runs, built once for every law (picklable)."""

    def __init__(self, family: Family, runs: int, tau_s: float, start: int = 0):
        from ..sim.batch import BatchPlant
        padded = -(-runs // BATCH_ALIGN) * BATCH_ALIGN
        sc = family.scenario
        plants = sc.draw(padded, start)
        self.runs = runs
        self.events = ([profile_events(p, f) for p, f in plants.events[:runs]]
                       if plants.events else [()] * runs)
        self.plant = BatchPlant.from_draws(plants, steps=sc.steps, tau_s=tau_s, x0=sc.x0)


def family_metrics(config: AutopilotConfig, family: Family, draws: FamilyDraws,
                   battery: Battery) -> dict[str, np.ndarray]:
    """Simulate ``config`` on a family's draws and return the per-run metrics."""
    from ..sim.batch import simulate_batch
    sc = family.scenario
    res = simulate_batch(config, draws.plant, steps=sc.steps, reference=sc.reference,
                         record=('phi', 'dD', 'dD_demanded'))
    R = draws.runs
    has_events = any(draws.events)
    return event_metrics(res.t, res.phi[:R], res.roll_command, res.dD[:R],
                         res.dD_demanded[:R], config.tau_s, settle_s=battery.settle_s,
                         bands_deg=battery.bands_deg,
                         events=draws.events if has_events else None,
                         max_abs_roll_deg=sc.spec.max_abs_roll_deg)


def p95(v) -> float:
    """P95 (inverted CDF: an actual run's value; nan counts as inf)."""
    v = np.asarray(v, dtype=float)
    v = np.where(np.isnan(v), np.inf, v)
    return float(np.quantile(v, 0.95, method='inverted_cdf'))


def _json(v: float):
    return None if v is None or not math.isfinite(v) else round(float(v), 6)


def cell_stats(m: Mapping[str, np.ndarray], bands: Sequence[float]) -> dict:
    """Figures of one family x law cell from its per-run metrics."""
    from .montecarlo import wilson_interval
    n = int(m['bounded'].size)
    out = {'runs': n}
    for b in bands:
        k = int(np.sum(m[success_key(b)]))
        lo, hi = wilson_interval(k, n)
        out[success_key(b)] = {'rate': k / n, 'wilson95': [lo, hi]}
    out['bounded_rate'] = float(np.mean(m['bounded']))
    for name in ('rms_after_settling_deg', 'peak_after_settling_deg', 'total_variation_deg',
                 'peak_abs_dD_deg'):
        out[f'p95_{name}'] = p95(m[name])
    out['p50_rms_after_settling_deg'] = float(np.quantile(
        np.where(np.isnan(m['rms_after_settling_deg']), np.inf,
                 m['rms_after_settling_deg']), 0.5, method='inverted_cdf'))
    rec = np.asarray(m['recovery_time_s'], dtype=float)
    rec = rec[~np.isnan(rec)]
    out['p50_recovery_time_s'] = (float(np.quantile(rec, 0.5, method='inverted_cdf'))
                                  if rec.size else None)
    out['p95_recovery_time_s'] = (float(np.quantile(rec, 0.95, method='inverted_cdf'))
                                  if rec.size else None)
    out['mean_saturation_time_s'] = float(np.mean(m['saturation_time_s']))
    return out


def regrets(cells: Mapping[str, dict], band: float) -> dict:
    """Per law: success regret [points] and RMS regret [%] against the family's best."""
    key = success_key(band)
    best_success = max(c[key]['rate'] for c in cells.values())
    best_rms = min(c['p95_rms_after_settling_deg'] for c in cells.values())
    judged = 'success and rms' if best_success >= JUDGE_ON_SUCCESS_FROM else 'rms'
    out = {}
    for law, c in cells.items():
        rms = c['p95_rms_after_settling_deg']
        if math.isfinite(best_rms) and best_rms > 0:
            rms_regret = 100.0 * (rms / best_rms - 1.0) if math.isfinite(rms) else math.inf
        else:
            rms_regret = 0.0 if rms == best_rms else math.inf
        out[law] = {'success_pts': 100.0 * (best_success - c[key]['rate']),
                    'rms_pct': rms_regret, 'judged_on': judged}
    return out


def worst_case(report: dict, laws: Sequence[str], split: str) -> dict:
    """Per law: the largest success regret (counted families) and RMS regret over a split."""
    out = {}
    for law in laws:
        succ, rms, where_s, where_r = 0.0, 0.0, None, None
        for fam in report['families'].values():
            if fam['split'] != split:
                continue
            r = fam['regret'][law]
            if r['judged_on'] != 'rms' and r['success_pts'] > succ:
                succ, where_s = r['success_pts'], fam['name']
            if r['rms_pct'] > rms:
                rms, where_r = r['rms_pct'], fam['name']
        out[law] = {'success_pts': succ, 'success_family': where_s, 'rms_pct': rms,
                    'rms_family': where_r,
                    'combined': max(succ / SUCCESS_TOLERANCE_PTS, rms / RMS_TOLERANCE_PCT)}
    return out


def recommend(worst: Mapping[str, dict]) -> str:
    """Law with the smallest combined worst-case regret (ties: smaller RMS regret)."""
    return min(worst, key=lambda law: (worst[law]['combined'], worst[law]['rms_pct'], law))


def run_battery(battery: Battery, configs: Mapping[str, AutopilotConfig], runs: int, *,
                sources: Mapping[str, str] | None = None, keep_runs: bool = False,
                progress=None) -> dict:
    """Every law on every family: the report (JSON-ready but for inf) and, optionally, runs."""
    t0 = time.perf_counter()
    laws = tuple(configs)
    report = {'battery': battery.name, 'seed': battery.seed, 'runs': runs,
              'settle_s': battery.settle_s, 'bands_deg': list(battery.bands_deg),
              'laws': list(laws), 'sources': dict(sources or {}), 'families': {}}
    per_run = {}
    for fam in battery.families:
        tf = time.perf_counter()
        by_tau: dict = {}
        cells, metrics = {}, {}
        for law, config in configs.items():
            if config.tau_s not in by_tau:
                by_tau[config.tau_s] = FamilyDraws(fam, runs, config.tau_s)
            m = family_metrics(config, fam, by_tau[config.tau_s], battery)
            cells[law] = cell_stats(m, battery.bands_deg)
            if keep_runs:
                metrics[law] = {k: m[k] for k in ('rms_after_settling_deg',
                                                  'total_variation_deg')}
        report['families'][fam.name] = {
            'name': fam.name, 'split': fam.split, 'seed': fam.scenario.seed,
            'description': fam.scenario.description, 'cells': cells,
            'regret': regrets(cells, battery.bands_deg[0]),
            'seconds': round(time.perf_counter() - tf, 3)}
        per_run[fam.name] = metrics
        if progress is not None:
            progress(fam.name, time.perf_counter() - tf)
    report['worst_case'] = {split: worst_case(report, laws, split) for split in SPLITS}
    report['recommended'] = recommend(report['worst_case']['held-out'])
    report['recommendation_rule'] = (
        'smallest worst-case regret over the held-out families, max(success regret / '
        f'{SUCCESS_TOLERANCE_PTS:g} points, P95 RMS regret / {RMS_TOLERANCE_PCT:g} %); '
        f'families whose best law succeeds < {JUDGE_ON_SUCCESS_FROM:.0%} at '
        f'{battery.bands_deg[0]:g} deg judged on P95 RMS alone')
    report['tv_ratio_to_pid'] = _tv_ratio(report, laws)
    report['seconds'] = round(time.perf_counter() - t0, 2)
    return (report, per_run) if keep_runs else report


def _tv_ratio(report: dict, laws) -> dict | None:
    if 'pid' not in laws:
        return None
    out = {}
    for law in laws:
        ratios = {}
        for name, fam in report['families'].items():
            pid = fam['cells']['pid']['p95_total_variation_deg']
            ratios[name] = fam['cells'][law]['p95_total_variation_deg'] / pid
        worst = max(ratios, key=ratios.get)
        out[law] = {'max': ratios[worst], 'family': worst}
    return out


def clean(obj):
    """Replace inf/nan by None, recursively (for JSON with allow_nan=False)."""
    if isinstance(obj, dict):
        return {k: clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [clean(v) for v in obj]
    if isinstance(obj, float):
        return _json(obj) if not math.isfinite(obj) else obj
    return obj


# --- outputs ------------------------------------------------------------------------------

def _pct(v) -> str:
    return f'{100 * v:.1f}'


def table_markdown(report: dict) -> str:
    """Return the family x law table (markdown): success with intervals, P95s, regret."""
    bands = report['bands_deg']
    lines = []
    head = ['family', 'split', 'law'] + [f'success {b:g} deg [95 % CI]' for b in bands] + [
        'P95 RMS [deg]', 'P95 TV [deg]', 'P50 recovery [s]', 'regret succ [pts]',
        'regret RMS [%]']
    lines.append('| ' + ' | '.join(head) + ' |')
    lines.append('|' + '---|' * len(head))
    for fam in report['families'].values():
        best = min(fam['cells'], key=lambda law: fam['cells'][law][
            'p95_rms_after_settling_deg'])
        for law, c in fam['cells'].items():
            r = fam['regret'][law]
            succ = []
            for b in bands:
                s = c[success_key(b)]
                lo, hi = s['wilson95']
                succ.append(f"{_pct(s['rate'])} [{_pct(lo)}, {_pct(hi)}]")
            rec = c['p50_recovery_time_s']
            name = f'**{law}**' if law == best else law
            sr = f"{r['success_pts']:.1f}" + ('' if r['judged_on'] != 'rms' else ' (n/c)')
            lines.append('| ' + ' | '.join([
                fam['name'], fam['split'], name, *succ,
                f"{c['p95_rms_after_settling_deg']:.3f}", f"{c['p95_total_variation_deg']:.1f}",
                '-' if rec is None else f'{rec:.1f}', sr, f"{r['rms_pct']:.0f}"]) + ' |')
    return '\n'.join(lines) + '\n'


def worst_markdown(report: dict) -> str:
    """Worst-case regret per law and split, and the TV ratio to PID (markdown)."""
    lines = ['| law | held-out succ [pts] (family) | held-out RMS [%] (family) | '
             'training succ [pts] (family) | training RMS [%] (family) | max P95 TV / PID |',
             '|---|---|---|---|---|---|']
    tv = report.get('tv_ratio_to_pid') or {}
    for law in report['laws']:
        h, t = report['worst_case']['held-out'][law], report['worst_case']['training'][law]
        ratio = tv.get(law)
        lines.append(
            f"| {'**' + law + '**' if law == report['recommended'] else law} | "
            f"{h['success_pts']:.1f} ({h['success_family'] or '-'}) | "
            f"{h['rms_pct']:.0f} ({h['rms_family'] or '-'}) | "
            f"{t['success_pts']:.1f} ({t['success_family'] or '-'}) | "
            f"{t['rms_pct']:.0f} ({t['rms_family'] or '-'}) | "
            + (f"{ratio['max']:.2f} ({ratio['family']})" if ratio else '-') + ' |')
    return '\n'.join(lines) + '\n'


def write_figures(out_dir: Path, report: dict, per_run: dict) -> list[Path]:
    """regret.png (heat map of RMS regret, success regret annotated) and pareto_FAMILY.png."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    out_dir.mkdir(parents=True, exist_ok=True)
    laws, fams = report['laws'], list(report['families'])
    rms = np.array([[min(report['families'][f]['regret'][law]['rms_pct'], 300.0)
                     for law in laws] for f in fams])
    fig, ax = plt.subplots(figsize=(1.1 * len(laws) + 3, 0.38 * len(fams) + 1.8))
    im = ax.imshow(rms, cmap='magma_r', aspect='auto', vmin=0, vmax=max(50.0, rms.max()))
    for i, f in enumerate(fams):
        for j, law in enumerate(laws):
            r = report['families'][f]['regret'][law]
            ax.text(j, i, f"{r['rms_pct']:.0f}%\n{r['success_pts']:.0f}pt", ha='center',
                    va='center', fontsize=6,
                    color='white' if rms[i, j] > 0.6 * max(50.0, rms.max()) else 'black')
    ax.set_xticks(range(len(laws)), laws, rotation=30, ha='right')
    ax.set_yticks(range(len(fams)), [f"{f} ({report['families'][f]['split'][0]})"
                                     for f in fams])
    fig.colorbar(im, ax=ax, label='regret of P95 RMS after settling [%] (capped at 300)')
    ax.set_title(f"Regret per family (t: training, h: held-out); seed {report['seed']}, "
                 f"{report['runs']} runs", fontsize=9)
    fig.tight_layout()
    paths = [out_dir / 'regret.png']
    _save(fig, paths[0])
    plt.close(fig)
    for f in fams:
        fig, ax = plt.subplots(figsize=(5.5, 4))
        for law in laws:
            m = per_run.get(f, {}).get(law)
            c = report['families'][f]['cells'][law]
            if m is not None:
                ax.scatter(m['total_variation_deg'][:300], m['rms_after_settling_deg'][:300],
                           s=3, alpha=0.25)
            ax.scatter([c['p95_total_variation_deg']], [c['p95_rms_after_settling_deg']],
                       marker='D', s=40, edgecolor='k', label=law,
                       color=ax.collections[-1].get_facecolor()[0] if m is not None else None)
        ax.set_xlabel('TV of dD [deg] (diamond: P95)')
        ax.set_ylabel('RMS roll error after settling [deg]')
        ax.set_yscale('log')
        ax.set_title(f"{f} ({report['families'][f]['split']})", fontsize=9)
        ax.legend(fontsize=6)
        fig.tight_layout()
        p = out_dir / f'pareto_{f}.png'
        _save(fig, p)
        plt.close(fig)
        paths.append(p)
    return paths


def _save(fig, path: Path) -> None:
    tmp = path.with_name(path.name + '.tmp.png')
    fig.savefig(tmp, dpi=110)
    tmp.replace(path)


def write_outputs(out_dir: str | Path, report: dict, per_run: dict | None,
                  figures: bool = True) -> list[Path]:
    """Write report.json, table.md (family x law and worst case) and the figures."""
    import json
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, text in (('report.json', json.dumps(clean(report), indent=1,
                                                  allow_nan=False) + '\n'),
                       ('table.md', f"Recommended: **{report['recommended']}** "
                                    f"({report['recommendation_rule']}).\n\n"
                                    + worst_markdown(report) + '\n' + table_markdown(report))):
        p = out_dir / name
        tmp = p.with_name(p.name + '.tmp')
        tmp.write_text(text)
        tmp.replace(p)
        paths.append(p)
    if figures and per_run is not None:
        paths += write_figures(out_dir, report, per_run)
    return paths

"""Monte Carlo study: one scenario, N drawn plants, several laws, stated metrics.

All laws see the same N plants, disturbances and noise sequences (common random numbers),
so differences between laws are not sampling noise. Outputs in the chosen directory:

- ``runs.csv``: one row per run and law: the run's draws and every metric;
- ``summary.md``: P50, P95, worst (the largest: every metric is lower-is-better) and the
  success rate per law and metric;
- ``box_<metric>.png`` per headline metric and ``boxplots.png`` with all of them.

Percentiles are ``numpy.quantile(..., method='inverted_cdf')`` (an actual run's value, so
an infinite settling time stays infinite instead of turning into nan). In the JSON,
infinite values (never settled) and undefined ones (no sliding variable) are ``null``.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path
import sys
import time
from typing import Sequence, TextIO

import numpy as np

from .autopilot import LAWS
from .batch import BatchPlant, simulate_batch
from .metrics import evaluate, METRICS
from .scenarios import Scenario
from .simulation import SLIDING_LAWS

DEFAULT_LAWS = ('dsmc', 'mrsmc', 'dsmc-de', 'pid', 'lqr')
HEADLINE = ('rms_tracking_error_deg', 'settling_time_s', 'settling_time_spec_s',
            'overshoot_pct', 'steady_error_deg', 'total_variation_deg', 'max_abs_dD_deg')
"""Metrics in the JSON report and the box plots (every metric is in runs.csv)."""
DRAW_COLUMNS = ('gain_scale', 'pole_scale', 'disturbance_deg', 'disturbance_sine_deg',
                'noise_deg', 'seed')


def parse_laws(text: str) -> tuple[str, ...]:
    """Comma-separated law names, validated against the registry."""
    laws = tuple(v.strip() for v in text.split(',') if v.strip())
    if not laws:
        raise ValueError('--laws needs at least one law')
    unknown = [v for v in laws if v not in LAWS]
    if unknown:
        raise ValueError(f'unknown laws {unknown}; choose from {sorted(LAWS)}')
    if len(set(laws)) != len(laws):
        raise ValueError(f'--laws lists a law twice: {text}')
    return laws


def _quantiles(v: np.ndarray) -> dict:
    v = v[~np.isnan(v)]
    if v.size == 0:
        return {'p50': math.nan, 'p95': math.nan, 'worst': math.nan}
    q = np.quantile(v, [0.5, 0.95], method='inverted_cdf')
    return {'p50': float(q[0]), 'p95': float(q[1]), 'worst': float(np.max(v))}


def _progress(stream: TextIO | None, done: int, total: int, label: str) -> None:
    if stream is None:
        return
    width = 30
    filled = int(width * done / total)
    stream.write(f'\r[{"#" * filled}{"-" * (width - filled)}] {done}/{total} {label:12s}')
    if done == total:
        stream.write('\n')
    stream.flush()


def run_study(scenario: Scenario, runs: int, laws: Sequence[str] = DEFAULT_LAWS, *,
              progress: TextIO | None = None) -> tuple[dict, dict, list]:
    """Simulate every law on the same ``runs`` plants.

    Returns
    -------
    metrics : dict
        law -> metric name -> ndarray (runs,) (plus ``bounded``, ``success``).
    timing : dict
        law -> wall time of its batch simulation and metrics [s].
    plants : list of PlantOptions
        The drawn plants, run by run.
    """
    plants = scenario.sample_plants(runs)
    config0 = scenario.config(laws[0])
    batch_plant = BatchPlant.from_options(plants, steps=scenario.steps, tau_s=config0.tau_s,
                                          x0=scenario.x0)
    results, timing = {}, {}
    for i, law in enumerate(laws):
        _progress(progress, i, len(laws), law)
        t0 = time.perf_counter()
        config = scenario.config(law)
        res = simulate_batch(config, batch_plant, steps=scenario.steps,
                             reference=scenario.reference,
                             record=('phi', 's', 'dD', 'dD_demanded'))
        results[law] = evaluate(res.t, res.phi, res.roll_command, res.dD, res.dD_demanded,
                                config.tau_s, s=res.s if law in SLIDING_LAWS else None,
                                spec=scenario.spec)
        timing[law] = time.perf_counter() - t0
    _progress(progress, len(laws), len(laws), 'done')
    return results, timing, plants


def report(scenario: Scenario, runs: int, results: dict) -> dict:
    """Build the JSON report: success rate and P50/P95/worst of the headline metrics per law."""
    out = {'scenario': scenario.name, 'runs': runs, 'laws': {}}
    for law, m in results.items():
        entry = {'success_rate': float(np.mean(m['success']))}
        for name in HEADLINE:
            entry[name] = {k: (v if math.isfinite(v) else None)
                           for k, v in _quantiles(m[name]).items()}
        out['laws'][law] = entry
    return out


def write_runs_csv(path: Path, results: dict, plants: list) -> Path:
    """One row per run and law."""
    with path.open('w', newline='') as f:
        w = csv.writer(f)
        w.writerow(['run', 'law', *DRAW_COLUMNS, *METRICS, 'bounded', 'success'])
        for law, m in results.items():
            for i, p in enumerate(plants):
                w.writerow([i, law, *(getattr(p, c) for c in DRAW_COLUMNS),
                            *(repr(float(m[name][i])) for name in METRICS),
                            int(m['bounded'][i]), int(m['success'][i])])
    return path


def _fmt(v: float) -> str:
    if math.isnan(v):
        return '—'
    if math.isinf(v):
        return 'inf'
    return f'{v:.4g}'


def write_summary(path: Path, scenario: Scenario, runs: int, results: dict) -> Path:
    """summary.md: success rates, then P50 / P95 / worst per metric and law."""
    laws = list(results)
    lines = [f'# Monte Carlo: {scenario.name}', '', scenario.description, '',
             f'{runs} runs x {scenario.steps} steps, reference `{scenario.reference_spec}`, '
             f'seed {scenario.seed}. Success: bounded (|phi| <= '
             f'{scenario.spec.max_abs_roll_deg:g} deg), settling into the '
             f'{scenario.spec.settling_band_pct:g} % band within '
             f'{scenario.spec.settling_time_s:g} s, overshoot <= '
             f'{scenario.spec.overshoot_pct:g} %, steady error <= '
             f'{scenario.spec.steady_error_deg:g} deg. Definitions: '
             '`p15035_autopilot/metrics.py`. `inf`: not settled within the run; '
             '`—`: not defined for the law.', '',
             '| law | success rate | bounded |', '| --- | --- | --- |']
    for law in laws:
        m = results[law]
        lines.append(f'| {law} | {np.mean(m["success"]):.1%} | {np.mean(m["bounded"]):.1%} |')
    for name in METRICS:
        lines += ['', f'## {name}', '', '| law | P50 | P95 | worst |', '| --- | --- | --- | --- |']
        for law in laws:
            q = _quantiles(results[law][name])
            lines.append(f'| {law} | {_fmt(q["p50"])} | {_fmt(q["p95"])} | {_fmt(q["worst"])} |')
    path.write_text('\n'.join(lines) + '\n')
    return path


def write_boxplots(out_dir: Path, scenario: Scenario, results: dict) -> list[Path]:
    """Write a box plot per headline metric (infinite values drawn at the run length)."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    duration = scenario.steps * scenario.config('dsmc').tau_s
    laws = list(results)
    paths = []

    def draw(ax, name):
        data = []
        for law in laws:
            v = np.asarray(results[law][name], dtype=float)
            v = v[~np.isnan(v)]
            data.append(np.where(np.isinf(v), duration, v))
        ax.boxplot(data, tick_labels=laws, whis=(5, 95), showfliers=True)
        ax.set_title(name + (' (inf at run length)' if name.startswith('settling') else ''),
                     fontsize=9)
        ax.grid(True, axis='y', alpha=0.3)
        if name in ('total_variation_deg', 'rms_tracking_error_deg', 'max_abs_dD_deg'):
            if all(d.size and np.min(d) > 0 for d in data):
                ax.set_yscale('log')

    for name in HEADLINE:
        fig, ax = plt.subplots(figsize=(6, 4))
        draw(ax, name)
        fig.suptitle(f'{scenario.name}: {len(next(iter(results.values()))[name])} runs',
                     fontsize=10)
        fig.tight_layout()
        p = out_dir / f'box_{name}.png'
        fig.savefig(p, dpi=100)
        plt.close(fig)
        paths.append(p)
    fig, axes = plt.subplots(1, len(HEADLINE), figsize=(4 * len(HEADLINE), 4))
    for ax, name in zip(axes, HEADLINE):
        draw(ax, name)
        ax.tick_params(axis='x', labelrotation=45)
    fig.suptitle(f'{scenario.name}: whiskers P5-P95', fontsize=10)
    fig.tight_layout()
    p = out_dir / 'boxplots.png'
    fig.savefig(p, dpi=90)
    plt.close(fig)
    paths.append(p)
    return paths


def montecarlo(scenario: Scenario, runs: int, laws: Sequence[str], out_dir: str | Path, *,
               progress: TextIO | None = None, figures: bool = True) -> dict:
    """Run the study and write runs.csv, summary.md and the box plots; returns the report."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    results, timing, plants = run_study(scenario, runs, laws, progress=progress)
    write_runs_csv(out_dir / 'runs.csv', results, plants)
    write_summary(out_dir / 'summary.md', scenario, runs, results)
    if figures:
        write_boxplots(out_dir, scenario, results)
    return report(scenario, runs, results)


def terminal_stream() -> TextIO | None:
    """Return stderr when it is a terminal (for the progress bar), else None."""
    return sys.stderr if sys.stderr.isatty() else None

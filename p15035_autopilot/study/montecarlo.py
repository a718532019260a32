"""Monte Carlo study: one scenario, N drawn plants, several laws, stated metrics.

All laws see the same N plants, disturbances and noise sequences (common random numbers),
so differences between laws are not sampling noise. Run i's draws depend only on
(scenario seed, i) (:meth:`~p15035_autopilot.sim.scenarios.Scenario.sample_plants`), so a
study can be cut into chunks of runs simulated anywhere (in this process or on Dask
workers) and still write the same bytes. Outputs in the chosen directory:

- ``runs.csv``: one row per run and law (run-major: every law of run 0, then run 1, ...):
  the run's draws and every metric, streamed chunk by chunk;
- ``summary.md``: the success rate with its 95 % Wilson interval, then P50, P95 and worst
  (the largest: every metric is lower-is-better) per law and metric;
- ``boxplots.png`` (one panel per headline metric, whiskers P5-P95, drawn from the
  quantiles) and ``pareto.png`` (P95 TV of dD against P95 RMS error per law, with a
  cloud of the first runs), unless figures are switched off.

Memory is bounded whatever the number of runs: a chunk's trajectories are reduced to
per-run metrics at once, the metrics are appended to one binary file per law and metric,
and the quantiles are computed one (law, metric) column at a time (8 bytes per run).

Percentiles are ``numpy.quantile(..., method='inverted_cdf')`` (an actual run's value, so
an infinite settling time stays infinite instead of turning into nan). In the JSON,
infinite values (never settled) and undefined ones (no sliding variable) are ``null``.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
import os
from pathlib import Path
import shutil
import sys
import tempfile
import time
from typing import Iterator, Mapping, Sequence

import numpy as np

from ..control.autopilot import AutopilotConfig, LAWS
from ..sim.metrics import METRICS
from ..sim.scenarios import Scenario
from ..system.allocator import keep_freed_memory
from ..system.files import atomic_savefig, atomic_write

DEFAULT_LAWS = ('dsmc', 'mrsmc', 'dsmc-de', 'pid', 'lqr')
HEADLINE = ('rms_tracking_error_deg', 'settling_time_s', 'settling_time_spec_s',
            'overshoot_pct', 'steady_error_deg', 'total_variation_deg', 'max_abs_dD_deg')
"""Metrics of the box plots (every metric is in runs.csv, summary.md and the JSON)."""
DRAW_COLUMNS = ('gain_scale', 'pole_scale', 'disturbance_deg', 'disturbance_sine_deg',
                'noise_deg', 'seed')
CSV_HEADER = ('run', 'law', *DRAW_COLUMNS, *METRICS, 'bounded', 'success')
DEFAULT_CHUNK_RUNS = 4096
"""Runs simulated together: wide enough that numpy's per-call cost is small against the
work of a step (2.5x less time per run than 1000 here), narrow enough that a step's rows
stay in the L2 cache (about 30 rows of 32 kB); about 40 MB of trajectories per law and
chunk at 300 steps. A multiple of the 128-run draw blocks."""
BATCH_ALIGN = 8
"""Batch widths are padded to a multiple of this (see :func:`simulate_chunk`)."""
PARETO_SAMPLE = 1000
"""Runs per law drawn as the cloud of the Pareto plot."""
BOX_QUANTILES = (0.05, 0.25, 0.5, 0.75, 0.95)
CONFIDENCE = 0.95


class SchedulerError(RuntimeError):
    """A Dask scheduler could not be reached."""


class ClusterLost(RuntimeError):
    """The Dask cluster went away mid-study (scheduler gone, or no worker left)."""


NO_WORKER_PATIENCE_S = 10.0
"""A study on a cluster that has had no worker for this long stops (ClusterLost)."""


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


def study_configs(scenario: Scenario, laws: Sequence[str],
                  params: Mapping[str, Mapping] | None = None) -> dict[str, AutopilotConfig]:
    """Return each law's controller: the scenario's options, then its tuned parameters."""
    params = params or {}
    return {law: scenario.config(law).with_changes(**params.get(law, {})) for law in laws}


# --- one chunk of runs --------------------------------------------------------------------

@dataclass
class Chunk:
    """Runs ``start`` .. ``stop - 1`` of every law: their runs.csv rows and metrics."""

    start: int
    stop: int
    csv_text: bytes          # ASCII: written as is (no text layer in the writing process)
    metrics: dict            # law -> name -> ndarray (runs,), incl. bounded and success
    seconds: dict            # law -> wall time of its simulation and metrics [s]


def batch_plants(scenario: Scenario, plants, tau_s: float):
    """Return the :class:`~p15035_autopilot.sim.batch.BatchPlant` of ``plants`` (one batch).

    Building it (perturbed models, disturbance and noise sequences) costs several times
    the simulation of one law, and the simulator only reads it: build it once per batch
    of plants and hand it to :func:`law_metrics` for every law and candidate.
    """
    from ..model.plant_options import PlantDraws
    from ..sim.batch import BatchPlant
    build = BatchPlant.from_draws if isinstance(plants, PlantDraws) else BatchPlant.from_options
    return build(plants, steps=scenario.steps, tau_s=tau_s, x0=scenario.x0)


def law_metrics(config: AutopilotConfig, scenario: Scenario, plants, parts=None) -> dict:
    """Simulate ``config`` on ``plants`` (one batch) and return every metric per run.

    ``plants`` is a PlantDraws, a list of PlantOptions or the BatchPlant
    :func:`batch_plants` built of them (for the same sample period). ``parts``: see
    :func:`~p15035_autopilot.sim.batch.simulate_batch`.
    """
    from ..sim.batch import BatchPlant, simulate_batch
    from ..sim.metrics import evaluate
    from ..sim.simulation import SLIDING_LAWS
    keep_freed_memory()          # once per process (here, a local worker or a Dask worker)
    batch_plant = (plants if isinstance(plants, BatchPlant)
                   else batch_plants(scenario, plants, config.tau_s))
    sliding = config.law in SLIDING_LAWS     # the sliding variable only where it is read
    res = simulate_batch(config, batch_plant, steps=scenario.steps,
                         reference=scenario.reference,
                         record=('phi', 's', 'dD', 'dD_demanded') if sliding else (
                             'phi', 'dD', 'dD_demanded'), parts=parts)
    return evaluate(res.t, res.phi, res.roll_command, res.dD, res.dD_demanded, config.tau_s,
                    s=res.s if sliding else None, spec=scenario.spec)


def simulate_chunk(scenario: Scenario, configs: Mapping[str, AutopilotConfig], start: int,
                   stop: int) -> Chunk:
    """Simulate runs ``start`` .. ``stop - 1`` of every law (a picklable unit of work).

    The batch is padded with the following runs to a multiple of :data:`BATCH_ALIGN`
    (their results are dropped): BLAS and numpy's SIMD loops round a column differently
    depending on the batch width modulo the vector width, and an aligned width makes each
    run's result, to the last bit, independent of how the study is chunked.
    """
    keep_freed_memory()
    runs = stop - start
    padded = -(-runs // BATCH_ALIGN) * BATCH_ALIGN
    plants = scenario.draw(padded, start)
    metrics, seconds = {}, {}
    built: dict = {}                # one BatchPlant per sample period, shared by the laws
    for law, config in configs.items():
        t0 = time.perf_counter()
        if config.tau_s not in built:
            built[config.tau_s] = batch_plants(scenario, plants, config.tau_s)
        m = law_metrics(config, scenario, built[config.tau_s])
        metrics[law] = {k: v[:runs] for k, v in m.items()}
        seconds[law] = time.perf_counter() - t0
    return Chunk(start, stop, csv_rows(start, runs, plants, metrics).encode(), metrics,
                 seconds)


_DIGITS = np.array(['0', '1'], dtype=object)


def csv_rows(start: int, runs: int, plants, metrics: Mapping[str, Mapping]) -> str:
    """runs.csv rows of runs ``start`` .. ``start + runs - 1``, every law (run-major).

    One table of (run, law) rows written in bulk (:func:`~.csv_format.format_rows`:
    every float as its ``repr``, the index, law, seed and flags as text).
    """
    from .csv_format import format_rows, integers
    laws = list(metrics)
    table = np.empty((runs, len(laws), len(CSV_HEADER)))
    for j, c in enumerate(DRAW_COLUMNS, start=2):
        if c != 'seed':
            table[:, :, j] = np.asarray(plants.value(c)[:runs], dtype=np.float64)[:, None]
    first = 2 + len(DRAW_COLUMNS)
    for i, law in enumerate(laws):
        for j, name in enumerate(METRICS, start=first):
            table[:, i, j] = metrics[law][name]
    flags = []
    for name in ('bounded', 'success'):
        v = np.stack([np.asarray(metrics[law][name]) for law in laws], axis=1).ravel()
        v = v.astype(np.int64)                                   # written as str(int(v))
        flags.append(_DIGITS[v].tolist() if v.size and 0 <= v.min() and v.max() <= 1
                     else list(map(str, v.tolist())))
    index = integers(start, start + runs)
    text = {0: index if len(laws) == 1 else [i for i in index for _ in laws],
            1: laws[0] if len(laws) == 1 else laws * runs,
            2 + DRAW_COLUMNS.index('seed'): str(plants.base.seed),
            len(CSV_HEADER) - 2: flags[0], len(CSV_HEADER) - 1: flags[1]}
    return format_rows(table.reshape(runs * len(laws), len(CSV_HEADER)), text)


def chunk_bounds(runs: int, chunk_runs: int) -> list[tuple[int, int]]:
    """[(start, stop)] cutting ``runs`` runs into chunks of at most ``chunk_runs``."""
    if runs < 1:
        raise ValueError(f'runs >= 1 failed (runs = {runs})')
    if chunk_runs < 1:
        raise ValueError(f'chunk_runs >= 1 failed (chunk_runs = {chunk_runs})')
    return [(a, min(a + chunk_runs, runs)) for a in range(0, runs, chunk_runs)]


# --- executors ----------------------------------------------------------------------------

QUIET_DASK = {'distributed.admin.tick.interval': '1s',
              'distributed.admin.system-monitor.interval': '2s',
              'distributed.worker.profile.enabled': False}
"""Dask settings of the processes a study starts (the client, a LocalCluster's workers).

Every distributed process checks its event loop every 20 ms and samples its own state
every 0.5 s, and a worker samples its thread's stack every 10 ms for the dashboard's
profile: measured here, an idle one-thread worker used 4 % of a core (1.3 s in 20 s with
its nanny), and on a busy 2-core machine the two workers' trees used 40 % more CPU than
the study did alone. With these: 0.2 s in 20 s. A cluster started outside is started
with the same settings as environment variables (docs/study.md, ``DASK_DISTRIBUTED__...``).
"""


def open_client(workers: int = 1, scheduler: str | None = None):
    """Return a dask.distributed Client: on ``scheduler``, or on a LocalCluster of ``workers``.

    The client (and a LocalCluster's workers) are made with :data:`QUIET_DASK`.

    Raises
    ------
    SchedulerError
        The scheduler cannot be reached (one line, for the CLI's exit 2).
    """
    import logging

    import dask
    from distributed import Client, LocalCluster
    with dask.config.set(QUIET_DASK):
        if scheduler:
            # A cluster lost mid-study is reported in one line (ClusterLost), not by the
            # client's reconnection warnings.
            logging.getLogger('distributed').setLevel(logging.CRITICAL)
            try:
                return Client(scheduler, timeout='5s')
            except (OSError, TimeoutError, ValueError) as exc:
                reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
                raise SchedulerError(f'cannot reach the Dask scheduler at {scheduler}: '
                                     f'{reason}') from None
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               dashboard_address=None, silence_logs=logging.ERROR)
        return Client(cluster)


def close_client(client) -> None:
    """Close a client and the LocalCluster it started (an external cluster is left running)."""
    if client is None:
        return
    cluster = getattr(client, 'cluster', None)
    try:
        client.close(timeout=5)
    except Exception:                      # noqa: B902 (a scheduler already gone)
        pass
    if cluster is not None:
        cluster.close()


def iter_chunks(scenario: Scenario, configs: Mapping[str, AutopilotConfig], runs: int, *,
                chunk_runs: int = DEFAULT_CHUNK_RUNS, client=None,
                jobs: int = 1) -> Iterator[Chunk]:
    """Yield the chunks of a study in run order, computed here, on local processes or Dask.

    ``jobs`` > 1 (and no client): that many local worker processes
    (:func:`~p15035_autopilot.study.local_pool.ordered_map`). On Dask or the local
    processes at most two chunks per worker are in flight, so the memory of this process
    stays bounded however many runs the study has.
    """
    bounds = chunk_bounds(runs, chunk_runs)
    if client is None and (jobs <= 1 or len(bounds) == 1):
        for a, b in bounds:
            yield simulate_chunk(scenario, configs, a, b)
        return
    if client is None:
        from concurrent.futures.process import BrokenProcessPool

        from .local_pool import ordered_map
        work = ((scenario, configs, a, b) for a, b in bounds)
        try:
            yield from ordered_map(simulate_chunk, work, min(jobs, len(bounds)))
        except BrokenProcessPool as exc:
            raise ClusterLost(f'a local worker process died ({_reason(exc)})') from None
        return
    try:
        yield from _on_cluster(client, scenario, configs, bounds)
    except _lost_errors() as exc:
        raise ClusterLost(f'the Dask cluster was lost ({_reason(exc)})') from None


def _lost_errors() -> tuple:
    """Exceptions that mean the cluster, not the chunk, failed (a chunk's own error passes)."""
    from concurrent.futures import CancelledError

    from distributed.scheduler import KilledWorker
    return CancelledError, KilledWorker, OSError, TimeoutError     # OSError: comm closed


TASK_CHUNK_LAWS = 4
"""Chunks x laws per Dask task (:func:`task_bounds`): pid's 4 chunks of 4096 runs take
about 1 s of a core, so that the scheduler's and the client's cost per task (tens of ms
of CPU, on the cores the workers use) stays a few per cent."""
TASKS_PER_WORKER = 4
"""At least this many tasks per worker when the study has the chunks for them (the last
tasks of a study leave the other workers idle: smaller tasks, shorter tail)."""
IN_FLIGHT_PER_WORKER = 3
"""Tasks submitted and not yet written, per worker: the result waited for may be on a
slow worker (sharing its core) while the others go on with the next ones."""


def task_bounds(bounds: Sequence[tuple[int, int]], laws: int, workers: int
                ) -> list[list[tuple[int, int]]]:
    """Group consecutive chunks into Dask tasks of about :data:`TASK_CHUNK_LAWS` chunk-laws.

    Parameters
    ----------
    bounds : sequence of (start, stop)
        The study's chunks, in run order (:func:`chunk_bounds`).
    laws : int
        Laws simulated per chunk (the cost of a chunk grows with them).
    workers : int
        Worker threads of the cluster (at least :data:`TASKS_PER_WORKER` tasks each).
    """
    per_task = max(1, TASK_CHUNK_LAWS // max(1, laws))
    per_task = max(1, min(per_task, len(bounds) // (TASKS_PER_WORKER * max(1, workers))))
    return [list(bounds[i:i + per_task]) for i in range(0, len(bounds), per_task)]


def simulate_chunks(scenario: Scenario, configs: Mapping[str, AutopilotConfig],
                    bounds: Sequence[tuple[int, int]]) -> Chunk:
    """Simulate consecutive chunks one after another and return them as one (a Dask task).

    Each chunk is :func:`simulate_chunk` (the same bytes), so memory is that of one chunk
    plus the rows and metrics of the others.
    """
    parts = [simulate_chunk(scenario, configs, a, b) for a, b in bounds]
    if len(parts) == 1:
        return parts[0]
    laws = parts[0].metrics
    return Chunk(parts[0].start, parts[-1].stop, b''.join(p.csv_text for p in parts),
                 {law: {k: np.concatenate([p.metrics[law][k] for p in parts])
                        for k in laws[law]} for law in laws},
                 {law: sum(p.seconds[law] for p in parts) for law in laws})


def _on_cluster(client, scenario, configs, bounds) -> Iterator[Chunk]:
    workers = sum(client.nthreads().values()) or 1
    tasks = task_bounds(bounds, len(configs), workers)
    in_flight = max(2, IN_FLIGHT_PER_WORKER * workers)
    # The scenario and the controllers (a few kB) travel with each task: nothing is
    # scattered, so no data lives on a worker that may die (a broadcast to a worker
    # killed meanwhile failed the whole study).
    configs = dict(configs)
    pending = []
    todo = iter(tasks)
    for group in todo:
        pending.append(client.submit(simulate_chunks, scenario, configs, group, pure=False))
        if len(pending) >= in_flight:
            break
    done = 0
    while pending:
        future = pending.pop(0)
        chunk = _result(client, future, done, len(tasks))
        future.release()
        done += 1
        nxt = next(todo, None)
        if nxt is not None:
            pending.append(client.submit(simulate_chunks, scenario, configs, nxt, pure=False))
        yield chunk


def _result(client, future, done: int, total: int,
            patience_s: float = NO_WORKER_PATIENCE_S) -> Chunk:
    """Wait for a chunk; ClusterLost when the scheduler goes or no worker is left.

    A worker that dies is replaced by Dask (its chunks run again elsewhere, with the
    same result); a cluster without workers would wait forever, so after ``patience_s``
    without one the study stops.
    """
    lost = f'the Dask cluster was lost after {done} of {total} tasks'
    alone_since = None
    while True:
        try:
            return future.result(timeout=1.0)
        except TimeoutError:
            pass
        except _lost_errors() as exc:
            raise ClusterLost(f'{lost} ({_reason(exc)})') from None
        try:
            workers = client.nthreads()
        except _lost_errors() as exc:      # the scheduler itself is gone
            raise ClusterLost(f'{lost} ({_reason(exc)})') from None
        now = time.monotonic()
        if workers:
            alone_since = None
        elif alone_since is None:
            alone_since = now
        elif now - alone_since >= patience_s:
            raise ClusterLost(f'{lost} (no worker for {patience_s:g} s)')


def _reason(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return f'{type(exc).__name__}: {text[0]}' if text else type(exc).__name__


# --- reduction ----------------------------------------------------------------------------

def _clean(v: float):
    return v if math.isfinite(v) else None


def quantiles(v: np.ndarray) -> dict:
    """P50, P95 and worst (max) of the defined values, plus the box-plot quantiles."""
    v = v[~np.isnan(v)]
    if v.size == 0:
        nan = math.nan
        return {'p50': nan, 'p95': nan, 'worst': nan, 'box': (nan,) * len(BOX_QUANTILES)}
    q = np.quantile(v, BOX_QUANTILES, method='inverted_cdf')
    return {'p50': float(q[2]), 'p95': float(q[4]), 'worst': float(np.max(v)),
            'box': tuple(float(x) for x in q)}


def wilson_interval(successes: int, runs: int,
                    confidence: float = CONFIDENCE) -> tuple[float, float]:
    """Wilson score interval of a success rate.

    The closed form (Wilson 1927; Agresti & Coull 1998), z from the standard library's
    NormalDist: importing scipy.stats would cost about 1 s of the command's fixed cost.
    test/test_montecarlo.py checks it against ``scipy.stats.binomtest(...).proportion_ci(
    method='wilson')``.
    """
    from statistics import NormalDist
    if runs < 1 or not 0 <= successes <= runs:
        raise ValueError(f'0 <= successes <= runs, runs >= 1 failed ({successes}, {runs})')
    z = NormalDist().inv_cdf(0.5 + confidence / 2)
    p = successes / runs
    z2n = z * z / runs
    centre = (p + z2n / 2) / (1 + z2n)
    half = z / (1 + z2n) * math.sqrt(p * (1 - p) / runs + z2n / (4 * runs))
    lo, hi = max(0.0, centre - half), min(1.0, centre + half)
    # Exact ends at 0 and n successes (the closed form is 0 and 1 there up to rounding).
    return (0.0 if successes == 0 else lo), (1.0 if successes == runs else hi)


class Reducer:
    """Per-run metrics of every law appended to binary files, reduced one column at a time."""

    COLUMNS = (*METRICS, 'bounded', 'success')

    def __init__(self, laws: Sequence[str], directory: Path):
        self.laws = tuple(laws)
        self.dir = Path(tempfile.mkdtemp(prefix='.reduce-', dir=directory))
        self.files = {(law, name): (self.dir / f'{i}_{j}.f8').open('wb')
                      for i, law in enumerate(self.laws)
                      for j, name in enumerate(self.COLUMNS)}
        self.sample = {law: {'rms_tracking_error_deg': [], 'total_variation_deg': []}
                       for law in self.laws}
        self.seconds = dict.fromkeys(self.laws, 0.0)
        self.runs = 0

    def add(self, chunk: Chunk) -> None:
        for law in self.laws:
            m = chunk.metrics[law]
            for name in self.COLUMNS:
                np.asarray(m[name], dtype=np.float64).tofile(self.files[law, name])
            room = PARETO_SAMPLE - len(self.sample[law]['rms_tracking_error_deg'])
            if room > 0:
                for name, kept in self.sample[law].items():
                    kept.extend(np.asarray(m[name][:room]).tolist())
            self.seconds[law] += chunk.seconds.get(law, 0.0)
        self.runs += chunk.stop - chunk.start

    def column(self, law: str, name: str) -> np.ndarray:
        f = self.files[law, name]
        f.flush()
        return np.fromfile(f.name, dtype=np.float64)

    def reduce(self) -> dict:
        """Return {law: {'success': k, 'bounded': k, metric: quantiles}} over every run."""
        out = {}
        for law in self.laws:
            entry = {'success': int(np.sum(self.column(law, 'success'))),
                     'bounded': int(np.sum(self.column(law, 'bounded'))),
                     'pareto_sample': {k: np.array(v) for k, v in self.sample[law].items()}}
            for name in METRICS:
                entry[name] = quantiles(self.column(law, name))
            out[law] = entry
        return out

    def close(self) -> None:
        for f in self.files.values():
            f.close()
        shutil.rmtree(self.dir, ignore_errors=True)


# --- reports ------------------------------------------------------------------------------

def report(scenario: Scenario, runs: int, stats: dict, sources: Mapping[str, str] | None = None
           ) -> dict:
    """JSON report: success rate with its Wilson interval and P50/P95/worst of every metric."""
    out = {'scenario': scenario.name, 'seed': scenario.seed, 'runs': runs, 'laws': {}}
    for law, st in stats.items():
        lo, hi = wilson_interval(st['success'], runs)
        entry = {'success_rate': st['success'] / runs, 'success_ci95': [lo, hi],
                 'successes': st['success'], 'bounded_rate': st['bounded'] / runs,
                 'params': (sources or {}).get(law, 'scenario defaults')}
        for name in METRICS:
            entry[name] = {k: _clean(st[name][k]) for k in ('p50', 'p95', 'worst')}
        out['laws'][law] = entry
    return out


def _fmt(v: float) -> str:
    if v is None or math.isnan(v):
        return '—'
    if math.isinf(v):
        return 'inf'
    return f'{v:.4g}'


def write_summary(path: Path, scenario: Scenario, runs: int, rep: dict) -> Path:
    """summary.md: success rates with intervals, then P50 / P95 / worst per metric and law."""
    lines = [f'# Monte Carlo: {scenario.name}', '', scenario.description, '',
             f'{runs} runs x {scenario.steps} steps, reference `{scenario.reference_spec}`, '
             f'seed {scenario.seed}. Success: bounded (|phi| <= '
             f'{scenario.spec.max_abs_roll_deg:g} deg), settling into the '
             f'{scenario.spec.settling_band_pct:g} % band within '
             f'{scenario.spec.settling_time_s:g} s, overshoot <= '
             f'{scenario.spec.overshoot_pct:g} %, steady error <= '
             f'{scenario.spec.steady_error_deg:g} deg. Definitions: '
             '`p15035_autopilot/metrics.py`. `inf`: not settled within the run; '
             '`—`: not defined for the law. Interval: 95 % Wilson score.', '',
             '| law | parameters | success rate | 95 % interval | bounded |',
             '| --- | --- | --- | --- | --- |']
    for law, e in rep['laws'].items():
        lo, hi = e['success_ci95']
        lines.append(f'| {law} | {e["params"]} | {e["success_rate"]:.1%} | '
                     f'[{lo:.1%}, {hi:.1%}] | {e["bounded_rate"]:.1%} |')
    for name in METRICS:
        lines += ['', f'## {name}', '', '| law | P50 | P95 | worst |', '| --- | --- | --- | --- |']
        for law, e in rep['laws'].items():
            q = e[name]
            lines.append(f'| {law} | {_fmt(_inf(q["p50"], name, e))} | '
                         f'{_fmt(_inf(q["p95"], name, e))} | {_fmt(_inf(q["worst"], name, e))} |')
    atomic_write(path, '\n'.join(lines) + '\n')
    return path


def _inf(v, name, entry):
    """None in the JSON is inf for the settling/rise times (never reached), else undefined."""
    if v is None and name in ('settling_time_s', 'settling_time_spec_s', 'rise_time_s') \
            and not all(entry[name][k] is None for k in ('p50', 'p95', 'worst')):
        return math.inf
    return v


def write_figures(out_dir: Path, scenario: Scenario, runs: int, stats: dict) -> list[Path]:
    """boxplots.png (whiskers P5-P95, from the quantiles) and pareto.png."""
    import matplotlib
    matplotlib.use('Agg')
    from matplotlib.figure import Figure

    duration = scenario.steps * scenario.config('dsmc').tau_s
    laws = list(stats)
    fig = Figure(figsize=(2.6 * len(HEADLINE), 3.6))
    axes = fig.subplots(1, len(HEADLINE))
    for ax, name in zip(axes, HEADLINE):
        boxes = []
        for law in laws:
            q = [duration if math.isinf(v) else v for v in stats[law][name]['box']]
            worst = stats[law][name]['worst']
            worst = duration if math.isinf(worst) else worst
            boxes.append({'label': law, 'whislo': q[0], 'q1': q[1], 'med': q[2], 'q3': q[3],
                          'whishi': q[4], 'fliers': [] if math.isnan(worst) else [worst]})
        boxes = [b for b in boxes if not math.isnan(b['med'])]
        if boxes:
            ax.bxp(boxes, showfliers=True)
        ax.set_title(name + (' (inf at run length)' if name.startswith('settling') else ''),
                     fontsize=8)
        ax.tick_params(axis='x', labelrotation=60, labelsize=7)
        ax.tick_params(axis='y', labelsize=7)
        ax.grid(True, axis='y', alpha=0.3)
    fig.suptitle(f'{scenario.name}, seed {scenario.seed}: {runs} runs; whiskers P5-P95, '
                 'marker: worst', fontsize=9)
    fig.subplots_adjust(left=0.03, right=0.99, bottom=0.25, top=0.85, wspace=0.35)
    paths = [out_dir / 'boxplots.png']
    atomic_savefig(fig, paths[0], dpi=80)

    fig = Figure(figsize=(6.0, 4.5))
    ax = fig.subplots()
    for i, law in enumerate(laws):
        color = f'C{i}'
        cloud = stats[law]['pareto_sample']
        ax.scatter(cloud['rms_tracking_error_deg'], cloud['total_variation_deg'], s=3,
                   alpha=0.15, color=color, linewidths=0)
        x = stats[law]['rms_tracking_error_deg']['p95']
        y = stats[law]['total_variation_deg']['p95']
        ax.scatter([x], [y], s=60, color=color, edgecolors='k', label=law, zorder=3)
        ax.annotate(law, (x, y), textcoords='offset points', xytext=(5, 5), fontsize=8)
    ax.set_xlabel('RMS roll error [deg] (large marker: P95 over the runs)')
    ax.set_ylabel('TV of dD [deg] (large marker: P95)')
    ax.set_yscale('log')
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(f'{scenario.name}, seed {scenario.seed}: chattering against tracking '
                 f'(cloud: first {min(runs, PARETO_SAMPLE)} runs)', fontsize=9)
    fig.subplots_adjust(left=0.12, right=0.97, bottom=0.12, top=0.92)
    paths.append(out_dir / 'pareto.png')
    atomic_savefig(fig, paths[1], dpi=90)
    return paths


# --- the study ----------------------------------------------------------------------------

def montecarlo(scenario: Scenario, runs: int, laws: Sequence[str], out_dir: str | Path, *,
               params: Mapping[str, Mapping] | None = None,
               sources: Mapping[str, str] | None = None, figures: bool = True,
               chunk_runs: int = DEFAULT_CHUNK_RUNS, client=None,
               progress: bool = False, jobs: int = 1) -> dict:
    """Run the study chunk by chunk; write runs.csv, summary.md and figures; return the report.

    Parameters
    ----------
    scenario : Scenario
        Scenario (its seed fixes every draw).
    runs : int
        Number of runs.
    laws : sequence of str
        Laws to fly.
    out_dir : path
        Output directory.
    params : mapping, optional
        law -> AutopilotConfig changes (tuned parameters).
    sources : mapping, optional
        law -> where its parameters came from (for the report).
    figures : bool
        Write boxplots.png and pareto.png.
    chunk_runs : int
        Runs per chunk.
    client : dask.distributed.Client, optional
        Compute the chunks on this client (None: in this process, or ``jobs`` local ones).
    progress : bool
        Show a progress bar (tqdm) on stderr.
    jobs : int
        Local worker processes when there is no client (1: this process); the output is
        the same bytes whatever the number.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    configs = study_configs(scenario, laws, params)
    reducer = Reducer(laws, out_dir)
    total = len(chunk_bounds(runs, chunk_runs))
    bar = None
    if progress:
        from tqdm import tqdm
        tqdm.monitor_interval = 0        # no monitor thread: the local workers are forked
        bar = tqdm(total=total, unit='chunk', file=sys.stderr, leave=False,
                   desc=f'{runs} runs in chunks of {chunk_runs}')
    # runs.csv appears complete or not at all: written under a temporary name, renamed
    # at the end, removed if the study stops (a lost cluster, an interrupt).
    fd, partial = tempfile.mkstemp(prefix='.runs.csv.', suffix='.partial', dir=out_dir)
    try:
        with open(fd, 'wb') as f:
            f.write((','.join(CSV_HEADER) + '\r\n').encode())
            for chunk in iter_chunks(scenario, configs, runs, chunk_runs=chunk_runs,
                                     client=client, jobs=jobs):
                f.write(chunk.csv_text)
                reducer.add(chunk)
                if bar is not None:              # a Dask task may hold several chunks
                    bar.update(-(-(chunk.stop - chunk.start) // chunk_runs))
        stats = reducer.reduce()
        os.replace(partial, out_dir / 'runs.csv')
    except BaseException:
        Path(partial).unlink(missing_ok=True)
        raise
    finally:
        if bar is not None:
            bar.close()
        reducer.close()
    rep = report(scenario, runs, stats, sources)
    write_summary(out_dir / 'summary.md', scenario, runs, rep)
    if figures:
        write_figures(out_dir, scenario, runs, stats)
    rep['seconds_per_law'] = {law: round(s, 3) for law, s in reducer.seconds.items()}
    return rep


def run_study(scenario: Scenario, runs: int, laws: Sequence[str] = DEFAULT_LAWS, *,
              params: Mapping[str, Mapping] | None = None) -> tuple[dict, dict, list]:
    """Simulate every law on the same ``runs`` plants, in memory (small studies).

    Returns
    -------
    metrics : dict
        law -> metric name -> ndarray (runs,) (plus ``bounded``, ``success``).
    timing : dict
        law -> wall time of its batch simulation and metrics [s].
    plants : list of PlantOptions
        The drawn plants, run by run.
    """
    chunk = simulate_chunk(scenario, study_configs(scenario, laws, params), 0, runs)
    return chunk.metrics, chunk.seconds, scenario.sample_plants(runs)


def terminal_stream():
    """Return stderr when it is a terminal (for the progress bar), else None."""
    return sys.stderr if sys.stderr.isatty() else None

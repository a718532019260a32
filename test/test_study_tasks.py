"""Dask tasks of a study: consecutive chunks grouped, each simulated as alone."""

from pathlib import Path

import numpy as np
from p15035_autopilot.sim.scenarios import load_scenario
from p15035_autopilot.study.montecarlo import (chunk_bounds, simulate_chunk, simulate_chunks,
                                               study_configs, task_bounds, TASK_CHUNK_LAWS,
                                               TASKS_PER_WORKER)
import pytest

ROBUST = Path(__file__).resolve().parents[1] / 'config' / 'scenarios' / 'robust.yaml'


@pytest.mark.parametrize('runs,chunk,laws,workers', [
    (1_000_000, 4096, 1, 2), (1_000_000, 4096, 7, 2), (400, 8, 2, 2), (10, 4, 1, 8),
    (4096 * 9 + 5, 4096, 1, 1)])
def test_tasks_cover_the_chunks_in_order(runs, chunk, laws, workers):
    bounds = chunk_bounds(runs, chunk)
    tasks = task_bounds(bounds, laws, workers)
    assert [b for group in tasks for b in group] == bounds          # each once, in order
    per_task = len(tasks[0])
    assert all(len(group) == per_task for group in tasks[:-1])
    assert 1 <= len(tasks[-1]) <= per_task
    assert 1 <= per_task <= max(1, TASK_CHUNK_LAWS // laws)
    if len(bounds) >= TASKS_PER_WORKER * workers:
        assert len(tasks) >= TASKS_PER_WORKER * workers


def test_a_task_is_its_chunks_one_after_another():
    sc = load_scenario(ROBUST)
    configs = study_configs(sc, ('pid', 'dsmc-de'), {})
    bounds = [(16, 24), (24, 32), (32, 37)]
    whole = simulate_chunks(sc, configs, bounds)
    parts = [simulate_chunk(sc, configs, a, b) for a, b in bounds]
    assert (whole.start, whole.stop) == (16, 37)
    assert whole.csv_text == b''.join(p.csv_text for p in parts)
    assert whole.csv_text.count(b'\r\n') == 2 * 21
    for law in configs:
        for name, v in whole.metrics[law].items():
            assert v.shape == (21,)
            np.testing.assert_array_equal(v, np.concatenate([p.metrics[law][name]
                                                             for p in parts]))

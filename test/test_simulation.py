"""Test the offline closed loop (p15035_autopilot.sim.simulation): actuator, runs, CSV, summary."""

import csv
import math

import numpy as np
from p15035_autopilot.control.autopilot import AutopilotConfig
from p15035_autopilot.model.references import Reference
from p15035_autopilot.sim.simulation import (Actuator, CSV_COLUMNS, PlantOptions, reaching_step,
                                             simulate, summary)
import pytest

X0 = (10.0, 0.0, 0.0, 0.0)


def test_actuator_delays_by_whole_samples_starting_from_zero():
    act = Actuator(delay_steps=2)
    assert [act.apply(v) for v in (1.0, 2.0, 3.0, 4.0)] == [0.0, 0.0, 1.0, 2.0]
    assert [Actuator().apply(v) for v in (5.0, -5.0)] == [5.0, -5.0]


def test_actuator_rate_limit_moves_at_most_rate_times_tau_per_sample():
    act = Actuator(rate_limit_deg_s=10.0, tau_s=0.2)  # 2 deg per sample
    out = [act.apply(7.0) for _ in range(5)]
    assert out == pytest.approx([2.0, 4.0, 6.0, 7.0, 7.0])
    assert np.all(np.abs(np.diff([0.0] + out)) <= 2.0 + 1e-12)


@pytest.mark.parametrize('kwargs, message', [
    ({'delay_steps': -1}, 'delay_steps >= 0'), ({'delay_steps': 0.5}, 'delay_steps >= 0'),
    ({'rate_limit_deg_s': 0.0}, 'rate_limit_deg_s > 0'),
    ({'rate_limit_deg_s': math.nan}, 'rate_limit_deg_s > 0')])
def test_bad_actuator_settings_are_refused_naming_the_condition(kwargs, message):
    with pytest.raises(ValueError, match=message):
        Actuator(**kwargs)


def test_a_delayed_plant_receives_the_command_one_sample_late():
    cfg = AutopilotConfig.of(estimator='true')
    base = simulate(cfg, steps=30, x0=X0)
    late = simulate(cfg, steps=30, x0=X0, plant=PlantOptions(delay_steps=1))
    # Same first sample, then the delayed loop leaves the undelayed trajectory.
    assert late.phi[0] == base.phi[0] and late.dD_demanded[0] == base.dD_demanded[0]
    assert abs(late.phi[1] - base.phi[1]) > 1e-6


def test_runs_are_reproducible_and_refuse_no_steps():
    cfg = AutopilotConfig.of()
    plant = PlantOptions(noise_deg=0.1, seed=4)
    a = simulate(cfg, steps=50, x0=X0, plant=plant)
    b = simulate(cfg, steps=50, x0=X0, plant=plant)
    assert np.array_equal(a.phi, b.phi) and np.array_equal(a.dD, b.dD)
    assert a.steps == 50 and a.t[-1] == pytest.approx(49 * 0.2)
    with pytest.raises(ValueError, match='steps >= 1'):
        simulate(cfg, steps=0)


def test_reaching_step_is_the_first_sign_change():
    assert reaching_step(np.array([3.0, 2.0, 1.0, -0.5, 0.4])) == 3
    assert reaching_step(np.array([1.0, 1.0, 1.0])) is None


def test_trajectory_csv_has_every_sample_and_the_recorded_values(tmp_path):
    r = simulate(AutopilotConfig.of(law='mrsmc'), steps=20, reference=Reference('step', 5.0))
    path = r.write_csv(tmp_path / 'sub' / 'trajectory.csv')
    with path.open() as f:
        rows = list(csv.reader(f))
    assert tuple(rows[0]) == tuple(CSV_COLUMNS) and len(rows) == 21
    phi = [float(row[CSV_COLUMNS.index('phi')]) for row in rows[1:]]
    assert phi == r.phi.tolist()  # repr round trip: exact


def test_summary_reports_the_band_facts_of_gao_laws_only():
    dsmc = summary(simulate(AutopilotConfig.of(), steps=400, x0=X0))
    assert dsmc['law'] == 'dsmc' and dsmc['steps'] == 400
    assert dsmc['qsm_band_measured'] == pytest.approx(2 * 0.3 * 0.2 / (2 - 0.4 * 0.2),
                                                      rel=0.02)
    pid = summary(simulate(AutopilotConfig.of(law='pid'), steps=100, x0=X0))
    assert pid['law'] == 'pid' and pid.get('qsm_band_measured') is None

"""The battery: file format, per-run event metrics, regret, the study and tune commands."""

import json
import math
from pathlib import Path

import numpy as np
from p15035_autopilot.cli.main import main
from p15035_autopilot.params.files import load_params
from p15035_autopilot.sim.event_metrics import event_metrics
from p15035_autopilot.sim.scenarios import ScenarioError
from p15035_autopilot.study import battery as B
import pytest

ROOT = Path(__file__).resolve().parents[1]
BATTERY = ROOT / 'config' / 'scenarios' / 'battery.yaml'
ISSUE_FAMILIES = ('constant_pos', 'constant_neg', 'step', 'ramp', 'slow_sine', 'fast_sine',
                  'gust', 'turbulence_light_matched', 'turbulence_light_unmatched',
                  'turbulence_moderate', 'noise', 'delay_jitter', 'wide_uncertainty',
                  'loss_of_effectiveness', 'stuck_elevon')


def test_shipped_battery_has_the_issue_families_and_a_split():
    bat = B.load_battery(BATTERY)
    names = [f.name for f in bat.families]
    assert set(ISSUE_FAMILIES) <= set(names)
    assert len(bat.split('training')) >= 4 and len(bat.split('held-out')) >= 4
    seeds = [f.scenario.seed for f in bat.families]
    assert len(set(seeds)) == len(seeds)
    moved = bat.with_seed(4242)
    assert [f.scenario.seed for f in moved.families] == [4242 * 100 + i
                                                         for i in range(len(names))]
    fam = {f.name: f for f in bat.families}
    stuck = fam['stuck_elevon'].scenario.sample_plants(50)
    assert all(p.fault is not None and p.fault.kind == 'stuck' for p in stuck)
    assert all(abs(p.fault.angle_deg) <= 3.0 for p in stuck)
    sine = fam['slow_sine'].scenario.sample_plants(50)
    assert all(20.0 <= p.disturbances[0].period_s <= 120.0 for p in sine)


@pytest.mark.parametrize('change, words', [
    (lambda d: d['families'][0].pop('split'), 'split'),
    (lambda d: d['families'].append(dict(d['families'][0])), 'twice'),
    (lambda d: d.update(families=[f for f in d['families'] if f['split'] == 'training']),
     'held-out'),
    (lambda d: d['families'][0].update(plant={'disturbances': [{'kind': 'wave'}]}), 'kind'),
    (lambda d: d.update(settle_s=100.0), 'before settle_s'),
])
def test_bad_batteries_are_refused_by_name(change, words):
    import yaml
    data = yaml.safe_load(BATTERY.read_text())
    change(data)
    with pytest.raises(ScenarioError, match=words):
        B.parse_battery(data)


def test_event_metrics_follow_their_definitions():
    tau = 0.2
    t = np.arange(100) * tau
    r = np.full(100, 10.0)
    phi = np.vstack([np.full(100, 10.0), np.full(100, 10.0), np.full(100, 10.0)])
    phi[0, :50] = 0.0                     # settles at 10 s exactly: nothing after
    phi[1, 60:70] = 10.8                  # event at 12 s: 0.8 deg for 2 s
    phi[2, 90:] = 9.4                     # outside 0.5 at the end: never recovers
    dD = np.zeros((3, 100))
    dD[1, ::2] = 1.0                      # TV 99 deg, peak 1
    demanded = dD.copy()
    demanded[2, :5] = 30.0                # 5 samples saturated
    m = event_metrics(t, phi, r, dD, demanded, tau, settle_s=10.0, bands_deg=(0.5, 1.0),
                      events=[(), (12.0,), (12.0,)])
    assert m['peak_after_settling_deg'] == pytest.approx([0.0, 0.8, 0.6])
    assert m['rms_after_settling_deg'][1] == pytest.approx(math.sqrt(10 * 0.64 / 50))
    assert math.isnan(m['recovery_time_s'][0])
    assert m['recovery_time_s'][1] == pytest.approx(70 * tau - 12.0)
    assert m['recovery_time_s'][2] == math.inf
    assert m['total_variation_deg'][1] == 99.0 and m['peak_abs_dD_deg'][1] == 1.0
    assert m['saturation_time_s'] == pytest.approx([0.0, 0.0, 1.0])
    assert list(m['success_0.5deg']) == [True, False, False]
    assert list(m['success_1deg']) == [True, True, True]


def _cell(success, rms):
    return {'success_0.5deg': {'rate': success}, 'p95_rms_after_settling_deg': rms}


def test_regret_is_against_the_best_law_and_low_success_families_go_by_rms():
    cells = {'a': _cell(0.9, 0.2), 'b': _cell(0.8, 0.3), 'c': _cell(0.95, 0.25)}
    r = B.regrets(cells, 0.5)
    assert r['c']['success_pts'] == 0.0 and r['a']['rms_pct'] == 0.0
    assert r['b']['success_pts'] == pytest.approx(15.0)
    assert r['b']['rms_pct'] == pytest.approx(50.0)
    assert r['a']['judged_on'] == 'success and rms'
    low = B.regrets({'a': _cell(0.3, 0.2), 'b': _cell(0.0, 0.4)}, 0.5)
    assert low['b']['judged_on'] == 'rms' and low['b']['success_pts'] == pytest.approx(30.0)
    report = {'families': {'f': {'name': 'f', 'split': 'held-out', 'regret': low},
                           'g': {'name': 'g', 'split': 'held-out', 'regret': r}}}
    worst = B.worst_case(report, ('a', 'b'), 'held-out')
    # In f (judged on RMS) b's 30-point success gap does not count; in g it loses 15.
    assert worst['b']['success_pts'] == pytest.approx(15.0)
    assert worst['b']['rms_pct'] == pytest.approx(100.0)
    assert B.recommend(worst) == 'a'


def test_study_command_writes_the_table_and_a_consistent_report(tmp_path, capsys):
    rc = main(['study', '--battery', str(BATTERY), '--laws', 'pid,dsmc-kf', '--runs', '8',
               '--seed', '4242', '--out', str(tmp_path), '--json'])
    assert rc == 0
    report = json.loads(capsys.readouterr().out)
    assert report['recommended'] in ('pid', 'dsmc-kf') and report['runs'] == 8
    on_disk = json.loads((tmp_path / 'report.json').read_text())
    assert on_disk['recommended'] == report['recommended']
    for fam in report['families'].values():
        regrets = fam['regret']
        assert min(r['success_pts'] for r in regrets.values()) == 0.0
        assert min(r['rms_pct'] for r in regrets.values()) == 0.0
        for c in fam['cells'].values():
            for band in ('0.5deg', '1deg'):
                s = c[f'success_{band}']
                assert s['wilson95'][0] <= s['rate'] <= s['wilson95'][1]
            assert c['success_1deg']['rate'] >= c['success_0.5deg']['rate']
    table = (tmp_path / 'table.md').read_text()
    assert table.count('| pid |') + table.count('| **pid** |') >= len(report['families'])
    assert (tmp_path / 'regret.png').stat().st_size > 10_000
    assert len(list(tmp_path.glob('pareto_*.png'))) == len(report['families'])


def test_study_refuses_a_missing_battery_in_one_line(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(['study', '--battery', str(tmp_path / 'none.yaml')])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert 'cannot read battery' in err and 'Traceback' not in err


def test_tune_battery_writes_loadable_sets_and_validates_on_other_draws(tmp_path, capsys):
    rc = main(['tune', '--battery', str(BATTERY), '--laws', 'pid', '--budget', '8',
               '--train-runs', '8', '--out', str(tmp_path), '--json'])
    assert rc == 0
    report = json.loads(capsys.readouterr().out)
    r = report['laws']['pid']
    assert r['evaluations'] <= 8 + 4
    assert set(r['training']['families']) == set(report['training_families'])
    assert 'constant_neg' not in report['training_families']
    assert math.isfinite(r['validation']['objective']) and report['validation_seed'] != report[
        'training_seed']
    # The shipped sets' objective (the mean) needs no reference figures.
    assert report['objective_name'] == 'mean' and 'reference' not in report
    params, _ = load_params(tmp_path)
    assert set(params) == {'pid'} and params['pid']['pid_kp_s'] == r['changes']['pid_kp_s']
    # The best candidate is never worse on the training draws than the starting one.
    assert r['training']['objective'] <= r['start']['training']['objective'] + 1e-12


def test_tune_battery_regret_objective_keeps_every_law_as_a_reference(tmp_path, capsys):
    rc = main(['tune', '--battery', str(BATTERY), '--laws', 'pid', '--budget', '8',
               '--train-runs', '6', '--objective', 'regret', '--out', str(tmp_path),
               '--json'])
    assert rc == 0
    report = json.loads(capsys.readouterr().out)
    # Every registered law's starting set is a reference (defaults without --start).
    assert report['objective_name'] == 'regret' and report['reference_laws'] == []
    assert set(report['reference']['training']) == set(report['training_families'])
    r = report['laws']['pid']
    assert r['training']['objective'] <= r['start']['training']['objective'] + 1e-12


def test_mean_objective_is_the_shipped_sets_cost_per_family():
    from p15035_autopilot.study.battery_tune import family_score
    f = {'success_rate': 0.9, 'p95_rms_after_settling_deg': 0.2,
         'p95_total_variation_deg': 50.0, 'p95_max_abs_dD_deg': 10.0}
    assert family_score(f) == pytest.approx(100 * 0.1 + 20 * 0.2)
    # The caps: 10 points per unit beyond 60 deg of TV and 20 deg of peak |dD|.
    assert family_score({**f, 'p95_total_variation_deg': 120.0}) == pytest.approx(14.0 + 10)
    assert family_score({**f, 'p95_max_abs_dD_deg': 30.0}) == pytest.approx(14.0 + 5)


def test_battery_objective_is_regret_in_tolerance_units_with_a_soft_worst_case():
    from p15035_autopilot.study.battery_tune import best_figures, combine, family_loss
    ref = {'success_rate': 0.9, 'p95_rms_after_settling_deg': 0.2}
    same = {**ref, 'p95_total_variation_deg': 50.0, 'p95_max_abs_dD_deg': 10.0}
    assert family_loss(same, ref) == pytest.approx(0.0)
    # 3 points of success and 15 % (in log) of P95 RMS are one unit each.
    worse = {**same, 'success_rate': 0.87, 'p95_rms_after_settling_deg': 0.2 * math.exp(0.15)}
    assert family_loss(worse, ref) == pytest.approx(2.0)
    # Where the reference succeeds below 50 % only the RMS counts (the study's rule).
    low = {'success_rate': 0.3, 'p95_rms_after_settling_deg': 0.2}
    assert family_loss({**same, 'success_rate': 0.0}, low) == pytest.approx(0.0)
    # The caps cost what they cost in points, over 3.
    assert family_loss({**same, 'p95_total_variation_deg': 120.0}, ref) == pytest.approx(10 / 3)
    # mean + soft max: between mean + max and mean + max + ln(n).
    losses = [0.0, 1.0, 5.0, -2.0]
    j = combine(losses)
    assert np.mean(losses) + 5.0 < j < np.mean(losses) + 5.0 + math.log(4)
    assert combine([3.0] * 4) == pytest.approx(3.0 + 3.0 + math.log(4))
    best = best_figures({'a': {'f': {'success_rate': 0.5, 'p95_rms_after_settling_deg': 0.3}},
                         'b': {'f': {'success_rate': 0.4, 'p95_rms_after_settling_deg': 0.2}}})
    assert best == {'f': {'success_rate': 0.5, 'p95_rms_after_settling_deg': 0.2}}

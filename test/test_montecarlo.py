"""p15035 montecarlo: JSON shape, files, consistency with single runs, errors."""

import csv
import json
from pathlib import Path
import subprocess
import sys

import numpy as np
from p15035_autopilot.cli.main import main
from p15035_autopilot.sim.metrics import evaluate
from p15035_autopilot.sim.scenarios import load_scenario
from p15035_autopilot.sim.simulation import simulate
from p15035_autopilot.study.montecarlo import HEADLINE, run_study, wilson_interval
import pytest

# slow: takes more than about 20 s
pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]
ROBUST = ROOT / 'config' / 'scenarios' / 'robust.yaml'
LAWS = 'dsmc,mrsmc,dsmc-de,pid,lqr'


def test_montecarlo_json_and_files(tmp_path, capsys):
    out = tmp_path / 'mc'
    assert main(['montecarlo', '--scenario', str(ROBUST), '--runs', '12', '--laws', LAWS,
                 '--out', str(out), '--json']) == 0
    report = json.loads(capsys.readouterr().out)
    assert report['scenario'] == 'robust' and report['runs'] == 12
    assert list(report['laws']) == LAWS.split(',')
    for law, entry in report['laws'].items():
        assert 0.0 <= entry['success_rate'] <= 1.0
        for metric in ('rms_tracking_error_deg', 'settling_time_s', 'overshoot_pct',
                       'total_variation_deg', 'max_abs_dD_deg'):
            q = entry[metric]
            assert set(q) == {'p50', 'p95', 'worst'}
            finite = [v for v in q.values() if v is not None]
            assert finite == sorted(finite)
    with (out / 'runs.csv').open() as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 12 * 5
    assert (out / 'summary.md').read_text().startswith('# Monte Carlo: robust')
    assert not (out / 'boxplots.png').exists()          # figures only on request
    for law, entry in report['laws'].items():
        lo, hi = entry['success_ci95']
        assert 0.0 <= lo <= entry['success_rate'] <= hi <= 1.0
        assert entry['successes'] == sum(int(r['success']) for r in rows if r['law'] == law)
        for metric in HEADLINE:
            assert set(entry[metric]) == {'p50', 'p95', 'worst'}
    # Without a constant-disturbance remedy Gao's DSMC keeps a steady offset (~0.75 deg).
    dsmc = [float(r['steady_error_deg']) for r in rows if r['law'] == 'dsmc']
    dsmc_de = [float(r['steady_error_deg']) for r in rows if r['law'] == 'dsmc-de']
    assert np.median(dsmc) > 0.3 > np.median(dsmc_de)


def test_study_rows_replay_as_single_runs():
    """Run i of the study is simulate() on plants[i]: same metrics to 1e-9."""
    sc = load_scenario(ROBUST)
    results, _, plants = run_study(sc, 4, ('pid', 'dsmc-de'))
    for law in ('pid', 'dsmc-de'):
        for i in (0, 3):
            r = simulate(sc.config(law), steps=sc.steps, x0=sc.x0, reference=sc.reference,
                         plant=plants[i])
            m = evaluate(r.t, r.phi, r.roll_command, r.dD, r.dD_demanded, 0.2,
                         s=r.s, spec=sc.spec)
            for name in ('rms_tracking_error_deg', 'total_variation_deg', 'max_abs_dD_deg',
                         'overshoot_pct'):
                assert results[law][name][i] == pytest.approx(m[name][0], rel=1e-9, abs=1e-12)
            assert results[law]['success'][i] == m['success'][0]


def test_no_progress_bar_without_terminal_and_usage_errors(tmp_path):
    env_py = sys.executable
    ok = subprocess.run([env_py, '-m', 'p15035_autopilot.cli.main', 'montecarlo', '--scenario',
                         str(ROBUST), '--runs', '3', '--laws', 'pid', '--out',
                         str(tmp_path / 'a')], capture_output=True, text=True, timeout=120)
    assert ok.returncode == 0, ok.stderr
    assert '[#' not in ok.stderr
    assert 'pid' in ok.stdout
    for args, message in ((['--laws', 'pid,nope'], 'unknown laws'),
                          (['--scenario', str(tmp_path / 'missing.yaml')], 'cannot read')):
        base = ['montecarlo', '--scenario', str(ROBUST), '--runs', '2', '--out',
                str(tmp_path / 'b')]
        if args[0] == '--scenario':
            base[2] = args[1]
        else:
            base += args
        bad = subprocess.run([env_py, '-m', 'p15035_autopilot.cli.main', *base],
                             capture_output=True, text=True, timeout=120)
        assert bad.returncode == 2
        assert message in bad.stderr and 'Traceback' not in bad.stderr


def test_figures_on_request(tmp_path):
    out = tmp_path / 'fig'
    assert main(['montecarlo', '--scenario', str(ROBUST), '--runs', '6', '--laws', 'pid,dsmc',
                 '--out', str(out), '--figures']) == 0
    for name in ('boxplots.png', 'pareto.png'):
        assert (out / name).read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'


def test_wilson_interval_matches_scipy():
    stats = pytest.importorskip('scipy.stats', reason='reference implementation')
    for k, n in ((0, 10), (3, 10), (10, 10), (990, 1000), (1, 1), (57, 200), (999, 1000)):
        ci = stats.binomtest(k, n).proportion_ci(confidence_level=0.95, method='wilson')
        assert wilson_interval(k, n) == pytest.approx((ci.low, ci.high), abs=1e-12)
    with pytest.raises(ValueError, match='successes <= runs'):
        wilson_interval(11, 10)


def test_runs_depend_only_on_seed_and_index():
    sc = load_scenario(ROBUST)
    whole = sc.sample_plants(20)
    assert sc.sample_plants(5, 15) == whole[15:]
    assert sc.with_seed(4242).sample_plants(5) != whole[:5]


def _csv(tmp_path, name, *extra):
    out = tmp_path / name
    assert main(['montecarlo', '--scenario', str(ROBUST), '--runs', '23', '--laws',
                 'dsmc-de,pid', '--seed', '4242', '--out', str(out), *extra]) == 0
    return (out / 'runs.csv').read_bytes()


def test_runs_csv_identical_whatever_the_chunks(tmp_path, capsys):
    whole = _csv(tmp_path, 'whole')
    assert _csv(tmp_path, 'chunks5', '--chunk-runs', '5') == whole
    assert _csv(tmp_path, 'chunks1', '--chunk-runs', '1') == whole
    lines = whole.decode().splitlines()
    assert len(lines) == 1 + 23 * 2
    head = [ln.split(',')[:2] for ln in lines[1:5]]
    assert head == [['0', 'dsmc-de'], ['0', 'pid'], ['1', 'dsmc-de'], ['1', 'pid']]


def test_runs_csv_identical_on_dask_workers(tmp_path):
    """In a child process: the LocalCluster's helpers (resource tracker) end with it."""
    pytest.importorskip('distributed', reason='dask.distributed runs the chunks')
    out = {}
    for workers in (1, 2):
        res = subprocess.run([sys.executable, '-m', 'p15035_autopilot.cli.main', 'montecarlo',
                              '--scenario', str(ROBUST), '--runs', '23', '--laws',
                              'dsmc-de,pid', '--seed', '4242', '--chunk-runs', '4',
                              '--workers', str(workers), '--out', str(tmp_path / f'w{workers}')],
                             capture_output=True, text=True, timeout=300)
        assert res.returncode == 0, res.stderr
        out[workers] = (tmp_path / f'w{workers}' / 'runs.csv').read_bytes()
    assert out[1] == out[2]
    assert out[1] == _csv(tmp_path, 'here')


def test_unreachable_scheduler_is_one_line_exit_2(tmp_path):
    pytest.importorskip('distributed', reason='dask.distributed client')
    bad = subprocess.run([sys.executable, '-m', 'p15035_autopilot.cli.main', 'montecarlo',
                          '--scenario', str(ROBUST), '--runs', '2', '--laws', 'pid',
                          '--out', str(tmp_path / 'x'), '--scheduler', 'tcp://127.0.0.1:9'],
                         capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2
    assert 'cannot reach the Dask scheduler at tcp://127.0.0.1:9' in bad.stderr
    assert 'Traceback' not in bad.stderr and len(bad.stderr.strip().splitlines()) == 1

"""The flight's Kalman variances: per rate, per law, and over a tuned set's."""

import argparse
from pathlib import Path

from p15035_autopilot.cli.fly import add_parser, flight_config
from p15035_autopilot.control.autopilot import AutopilotConfig
from p15035_autopilot.flight import aircraft as ac
from p15035_autopilot.flight.fly import (FLIGHT_DISTURBANCE_VAR_DEG2, FLIGHT_PROCESS_VAR_DEG2,
                                         flight_variances)
from p15035_autopilot.params.files import read_params
import pytest

ROOT = Path(__file__).resolve().parents[1]
SETS = ROOT / 'config' / 'tuned' / 'battery' / 'x8'
MODEL = ROOT / 'data' / 'aircraft' / 'x8' / 'identified_model.yaml'


def _parse(argv):
    p = argparse.ArgumentParser()
    add_parser(p.add_subparsers(dest='command'))
    return p.parse_args(['fly', *argv])


def test_variances_per_rate_and_law():
    kf5, kf50 = flight_variances(0.2, 'dsmc-kf'), flight_variances(0.02, 'dsmc-kf')
    assert kf5['disturbance_var_deg2'] == FLIGHT_DISTURBANCE_VAR_DEG2
    assert kf50['disturbance_var_deg2'] == pytest.approx(FLIGHT_DISTURBANCE_VAR_DEG2 / 100)
    assert kf5['process_var_deg2'] == FLIGHT_PROCESS_VAR_DEG2
    assert kf50['process_var_deg2'] == pytest.approx(FLIGHT_PROCESS_VAR_DEG2 / 10)
    # Laws that do not cancel the estimate keep the core's disturbance variance.
    for law in ('pid', 'dsmc', 'mrsmc', 'lqr', 'dsmc-de'):
        assert 'disturbance_var_deg2' not in flight_variances(0.2, law)
    for law in ('dsmc-hold', 'dsmc-sta'):
        assert 'disturbance_var_deg2' in flight_variances(0.2, law)


def test_a_tuned_set_flies_with_the_flight_variances_unless_flags_say(tmp_path):
    x8 = ac.find_aircraft('x8')
    law, changes = read_params(SETS / 'dsmc-kf.yaml')
    assert changes['disturbance_var_deg2'] != FLIGHT_DISTURBANCE_VAR_DEG2
    args = _parse(['--law', 'dsmc-kf', '--params', str(SETS), '--model', str(MODEL),
                   '--out', str(tmp_path)])
    config = flight_config(args, x8)
    for k, v in changes.items():              # the law's own parameters are the set's
        if not k.endswith('_var_deg2'):
            assert getattr(config, k) == (tuple(v) if isinstance(v, list) else v), k
    assert config.disturbance_var_deg2 == FLIGHT_DISTURBANCE_VAR_DEG2
    assert config.process_var_deg2 == FLIGHT_PROCESS_VAR_DEG2
    args = _parse(['--law', 'dsmc-kf', '--params', str(SETS), '--model', str(MODEL),
                   '--disturbance-var-deg2', '0.5', '--out', str(tmp_path)])
    assert flight_config(args, x8).disturbance_var_deg2 == 0.5
    pid = flight_config(_parse(['--law', 'pid', '--params', str(SETS), '--model',
                                str(MODEL), '--out', str(tmp_path)]), x8)
    assert pid.disturbance_var_deg2 == AutopilotConfig().disturbance_var_deg2

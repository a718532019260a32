"""AutopilotConfig validation: every field against its own conditions, whatever the law."""

import math

from p15035_autopilot.control.autopilot import AutopilotConfig, LateralAutopilot, LAWS
import pytest

# The examples: a value that belongs to another law than the one flying is refused
# all the same, so a later change of law can never fail on a value accepted earlier.
REFUSED = [
    ({'law': 'pid', 'eps': -1.0}, 'eps > 0 failed'),
    ({'law': 'lqr', 'sliding_poles': (3.0, 3.0, 3.0)}, 'sliding poles must lie inside'),
    ({'law': 'dsmc', 'reference_poles': (1.5, 0.6, 0.6, 0.6)}, 'reference poles must lie'),
    ({'pid_time_constant_s': math.inf}, 'pid_time_constant_s must be a finite number'),
    ({'de_filter_pole': 1.0}, '0 <= de_filter_pole < 1 failed'),
    ({'law': 'mrsmc', 'q': 6.0}, r'1 - q\*tau > 0 failed'),
    ({'law': 'dsmc', 'phi_r': 1.0}, '0 < phi_r < 1 failed'),
    ({'law': 'dsmc', 'pid_kp': -0.1}, '0 <= pid_kp < inf failed'),
    ({'law': 'pid', 'lqr_q_roll': 0.0}, 'lqr q_roll > 0 failed'),
    ({'law': 'lqr', 'surface': 'lq', 'sliding_poles': (0.5, 0.5)}, 'need 3, got 2'),
    ({'law': 'dsmc', 'estimator': 'true', 'measurement_var_deg2': 0.0},
     'measurement_var_deg2'),
    ({'eps': math.nan}, 'eps must be a finite number'),
    ({'trim_deg': 'one'}, 'trim_deg must be a finite number'),
    ({'elevon_limit_deg': -1.0}, 'limit_deg > 0 failed'),
    ({'law': 'sliding'}, 'unknown law'),
    ({'estimator': 'ekf'}, 'unknown estimator'),
    ({'surface': 'magic'}, 'unknown surface'),
    ({'model': 'nonesuch'}, 'nonesuch'),
]


@pytest.mark.parametrize('changes, message', REFUSED)
def test_every_field_is_checked_whatever_the_law(changes, message):
    with pytest.raises(ValueError, match=message):
        LateralAutopilot(AutopilotConfig.of(**changes))


@pytest.mark.parametrize('law', sorted(LAWS))
def test_a_valid_config_builds_every_law(law):
    """What is accepted under one law is accepted under all: switching never fails."""
    config = AutopilotConfig.of(law='dsmc', eps=2.6, q=1.0, de_filter_pole=0.8, pid_kp=0.2,
                             sliding_poles=(0.6, 0.5, 0.4), elevon_limit_deg=20.0)
    LateralAutopilot(config)
    ap = LateralAutopilot(config.with_changes(law=law))
    assert ap.law.name == law

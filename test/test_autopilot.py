"""AutopilotConfig validation: every field against its own conditions, whatever the law."""

import math

from p15035_autopilot.control.autopilot import AutopilotConfig, LateralAutopilot, LAWS
import pytest

# The examples: a value that belongs to another law than the one flying is refused
# all the same, so a later change of law can never fail on a value accepted earlier.
REFUSED = [
    ({'law': 'pid', 'eps': -1.0}, '0 < eps failed'),
    ({'law': 'lqr', 'sliding_poles': (3.0, 3.0, 3.0)}, '-1 < sliding_poles < 1 failed'),
    ({'law': 'dsmc', 'reference_poles': (1.5, 0.6, 0.6, 0.6)}, '-1 < reference_poles < 1 failed'),
    ({'pid_time_constant_s': math.inf}, 'pid_time_constant_s must be finite'),
    ({'de_filter_pole': 1.0}, '0 <= de_filter_pole < 1 failed'),
    ({'law': 'mrsmc', 'q_per_s': 6.0}, r'1 - q\*tau > 0 failed'),
    ({'law': 'dsmc', 'phi_r': 1.0}, '0 < phi_r < 1 failed'),
    ({'law': 'dsmc', 'pid_kp_s': -0.1}, '0 <= pid_kp_s failed'),
    ({'law': 'pid', 'lqr_q_roll': 0.0}, '0 < lqr_q_roll failed'),
    ({'law': 'lqr', 'surface': 'lq', 'sliding_poles': (0.5, 0.5)},
     'sliding_poles needs 3 values, got 2'),
    ({'law': 'dsmc', 'estimator': 'true', 'measurement_var_deg2': 0.0},
     'measurement_var_deg2'),
    ({'eps': math.nan}, 'eps must be finite'),
    ({'trim_deg': 'one'}, 'trim_deg must be of type float'),
    ({'elevon_limit_deg': -1.0}, '0 < elevon_limit_deg failed'),
    ({'law': 'sliding'}, 'unknown law'),
    ({'estimator': 'ekf'}, 'estimator must be one of'),
    ({'surface': 'magic'}, 'surface must be one of'),
    ({'model': 'nonesuch'}, 'nonesuch'),
]


@pytest.mark.parametrize('changes, message', REFUSED)
def test_every_field_is_checked_whatever_the_law(changes, message):
    with pytest.raises(ValueError, match=message):
        LateralAutopilot(AutopilotConfig.of(**changes))


@pytest.mark.parametrize('law', sorted(LAWS))
def test_a_valid_config_builds_every_law(law):
    """What is accepted under one law is accepted under all: switching never fails."""
    config = AutopilotConfig.of(law='dsmc', eps=2.6, q_per_s=1.0, de_filter_pole=0.8,
                                pid_kp_s=0.2, sliding_poles=(0.6, 0.5, 0.4),
                                elevon_limit_deg=20.0)
    LateralAutopilot(config)
    ap = LateralAutopilot(config.with_changes(law=law))
    assert ap.law.name == law

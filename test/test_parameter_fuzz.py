"""Parameter fuzz: no invalid configuration is accepted, no valid one refused (500 sets).

Each drawn set is judged twice: by LateralAutopilot (the core's own validation, what a node's
on-set callback runs) and by the conditions written out here independently from the
paper's and the laws' definitions. The two verdicts must agree, whatever law is selected.
"""

import math

from hypothesis import given, HealthCheck, settings, strategies as st
from p15035_autopilot.control.autopilot import AutopilotConfig, LateralAutopilot, LAWS

TAU = 0.2
SPECIAL = st.sampled_from([math.nan, math.inf, -math.inf, 0.0, -1.0])


def _maybe(good, bad):
    """Mostly a valid value, one time in 16 a bad one: about 40 % of sets are all valid."""
    return st.integers(0, 15).flatmap(lambda i: bad if i == 0 else good)


def _value(lo, hi, bad_lo, bad_hi):
    return _maybe(st.floats(lo, hi), st.one_of(SPECIAL, st.floats(bad_lo, bad_hi)))


POLE = _maybe(st.floats(-0.95, 0.95),
              st.one_of(st.sampled_from([1.0, -1.0, math.nan]), st.floats(1.0, 3.0)))

CONFIGS = st.fixed_dictionaries({
    'law': st.sampled_from(sorted(LAWS)),
    'q_per_s': _value(0.05, 4.9, 5.0, 9.0),                  # valid: 0 < q tau < 1
    'eps': _value(0.01, 3.0, -3.0, 0.0),
    'sliding_poles': st.tuples(POLE, POLE, POLE),
    'reference_poles': st.tuples(POLE, POLE, POLE, POLE),
    'phi_r': _value(0.01, 0.99, 1.0, 2.0),
    'de_filter_pole': _value(0.0, 0.99, 1.0, 2.0),
    'pid_time_constant_s': _value(0.05, 3.0, -3.0, 0.0),
    'pid_kp_s': _value(0.0, 1.0, -1.0, -1e-6),
    'pid_ki': _value(0.0, 1.0, -1.0, -1e-6),
    'lqr_q_roll': _value(0.01, 5.0, -1.0, 0.0),
    'measurement_var_deg2': _value(1e-3, 1.0, -1.0, 0.0),
    'elevon_limit_deg': _maybe(st.one_of(st.floats(5.0, 30.0), st.just(math.inf)),
                               st.floats(-5.0, 0.0)),
    'trim_deg': _value(-3.0, 3.0, 5.0, 40.0),
})


def _inside(poles):
    return all(math.isfinite(p) and abs(p) < 1.0 for p in poles)


def _valid(c) -> bool:
    finite = all(math.isfinite(c[k]) for k in (
        'q_per_s', 'eps', 'phi_r', 'de_filter_pole', 'pid_time_constant_s', 'pid_kp_s', 'pid_ki',
        'lqr_q_roll', 'measurement_var_deg2', 'trim_deg'))
    return (finite
            and c['eps'] > 0 and 0 < c['q_per_s'] * TAU < 1                     # Gao (17)
            and _inside(c['sliding_poles']) and _inside(c['reference_poles'])
            and 0 < c['phi_r'] < 1                                          # (34)
            and 0 <= c['de_filter_pole'] < 1
            and c['pid_time_constant_s'] > 0 and c['pid_kp_s'] >= 0 and c['pid_ki'] >= 0
            and c['lqr_q_roll'] > 0 and c['measurement_var_deg2'] > 0
            and c['elevon_limit_deg'] > 0 and abs(c['trim_deg']) < c['elevon_limit_deg'])


@settings(max_examples=500, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(CONFIGS)
def test_accepted_exactly_when_every_condition_holds(changes):
    try:
        LateralAutopilot(AutopilotConfig.of(**changes))
        accepted, reason = True, ''
    except ValueError as exc:
        accepted, reason = False, str(exc)
    assert accepted == _valid(changes), (changes, reason)
    if not accepted:
        assert reason          # a refusal always says which condition failed

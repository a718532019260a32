"""Hostile inputs against live nodes: stamps, quaternions, references, parameters, fuzz.

Domains 70-79, one per test. Each test waits for matched endpoints (the controller's
diagnostics report the publishers it matched on each input), never for a fixed time.
"""

import math

import pytest

rclpy = pytest.importorskip('rclpy', reason='rclpy (ros-rclpy) not installed')
hypothesis = pytest.importorskip('hypothesis', reason='hypothesis not installed')

from builtin_interfaces.msg import Time  # noqa: E402, I100
from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from hypothesis import given, HealthCheck, seed, settings, strategies as st  # noqa: E402
from msg_adapters import ros as adapters  # noqa: E402
from rcl_interfaces.msg import Parameter as ParameterMsg  # noqa: E402
from rcl_interfaces.srv import SetParameters  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from sensor_msgs.msg import Imu, JointState  # noqa: E402
from std_msgs.msg import Float64  # noqa: E402
from support.ros import NodeProcess, Probe  # noqa: E402

# ros: starts rclpy nodes or DDS participants; slow: takes more than about 20 s
pytestmark = [pytest.mark.ros, pytest.mark.slow]

RELIABLE = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
LIMIT_DEG = 25.0  # elevon_limit_deg of config/controller.yaml
INT32_MAX, UINT32_MAX = 2**31 - 1, 2**32 - 1


class Watch:
    """The controller's elevons (stamp ns, left, right) and diagnostics seen by a probe."""

    def __init__(self, probe):
        self.probe, self.elevons, self.raw_stamps, self.diags = probe, [], [], []
        self.imu = probe.node.create_publisher(Imu, 'imu', RELIABLE)
        self.roll = probe.node.create_publisher(Float64, 'roll_reference', RELIABLE)
        self.heading = probe.node.create_publisher(Float64, 'heading_reference', RELIABLE)
        probe.node.create_subscription(JointState, 'elevons', self._on_elevons, RELIABLE)
        probe.node.create_subscription(DiagnosticArray, '/diagnostics', self._on_diag,
                                       RELIABLE)

    def _on_elevons(self, msg):
        self.raw_stamps.append((msg.header.stamp.sec, msg.header.stamp.nanosec))
        self.elevons.append((adapters.stamp_to_ns(msg.header.stamp), *msg.position))

    def _on_diag(self, msg):
        self.diags.append((msg.status[0].level, adapters.diagnostic_values(msg)))

    def now_ns(self):
        return self.probe.node.get_clock().now().nanoseconds

    def value(self, key, default=None):
        return self.diags[-1][1].get(key, default) if self.diags else default

    def matched(self, *inputs):
        """Tell whether the controller matched our writer on each input (reader side)."""
        return all(int(self.value(f'{i}_publishers', 0)) >= 1 for i in inputs)

    def good_imu(self, roll_deg=3.0, stamp_ns=None):
        msg = adapters.attitude_to_imu(roll_deg, 0.0, self.now_ns() if stamp_ns is None
                                       else stamp_ns)
        self.imu.publish(msg)
        return adapters.stamp_to_ns(msg.header.stamp)

    def wait_diag(self, condition, timeout_s, what):
        """Spin until the latest diagnostics satisfy ``condition(level, values)``."""
        self.probe.wait_until(lambda: bool(self.diags) and condition(*self.diags[-1]),
                              timeout_s, what)


def _start(cleanup, domain_id, **params):
    probe = Probe(domain_id)
    cleanup.append(probe)
    watch = Watch(probe)
    ctl = NodeProcess('controller', domain_id, params)
    cleanup.append(ctl)
    watch.wait_diag(lambda level, v: watch.matched('imu', 'roll_reference',
                                                   'heading_reference'),
                    30, 'controller matched the probe on every input')
    return probe, watch, ctl


def _finite_within_limits(elevons):
    return all(math.isfinite(v) and abs(math.degrees(v)) <= LIMIT_DEG + 1e-9
               for _, *values in elevons for v in values)


def test_hostile_stamps_leave_the_imu_triggered_controller_running(cleanup):
    """Stamp sec = -5, then (2**31 - 1, 2**32 - 1), then valid samples: one command each."""
    probe, watch, ctl = _start(cleanup, 70, trigger='imu', imu_qos='reliable')
    for sec, nanosec in ((-5, 0), (INT32_MAX, UINT32_MAX), (0, 0), (INT32_MAX, 0)):
        msg = adapters.attitude_to_imu(2.0, 0.0, 0)
        msg.header.stamp = Time(sec=sec, nanosec=nanosec)
        watch.imu.publish(msg)
    valid, stamped = [], {}
    for _ in range(20):  # one at a time: the controller's reader keeps the last 10
        valid.append(watch.good_imu(3.0))
        probe.wait_until(lambda: any(e[0] == valid[-1] for e in watch.elevons[-5:]), 10,
                         'the command of a valid sample')
    stamped = {e[0]: e for e in watch.elevons if e[0] in valid}
    assert len(stamped) == len(valid)
    watch.wait_diag(lambda level, v: int(v['imu_dropped']) == 4, 5, '4 imu dropped')
    reason = watch.value('last_drop')
    assert 'imu' in reason and 'ahead' in reason, reason
    assert ctl.alive()
    assert _finite_within_limits(stamped.values()) and _finite_within_limits(watch.elevons)
    # Every published stamp is a valid Time, none wrapped negative.
    assert all(0 <= sec <= INT32_MAX and 0 <= ns < 10**9 for sec, ns in watch.raw_stamps)
    assert int(watch.value('callback_errors')) == 0
    assert ctl.sigint() == 0


@pytest.mark.parametrize('bad_q, why', [((1e308, 0.0, 0.0, 0.0), 'norm'),
                                        ((1.0, 0.0, 0.0, 0.0), 'out of range'),
                                        ((0.0, 0.0, 0.0, 0.0), 'normalised')])
def test_overflowing_quaternion_is_judged_like_its_direction(cleanup, bad_q, why):
    """(1e308, 0, 0, 0) puts the controller in its failsafe, as (1, 0, 0, 0) does."""
    probe, watch, ctl = _start(cleanup, 71 if bad_q[0] > 1 else 72 if bad_q[0] else 73)
    mode = {'bad': False}

    def publish():
        msg = adapters.attitude_to_imu(3.0, 0.0, watch.now_ns())
        if mode['bad']:
            o = msg.orientation
            o.x, o.y, o.z, o.w = bad_q
        watch.imu.publish(msg)

    probe.node.create_timer(0.05, publish)
    watch.wait_diag(lambda level, v: v['failsafe_state'] == 'OK', 20, 'controller OK')
    mode['bad'] = True
    watch.wait_diag(lambda level, v: v['failsafe_state'] in ('HOLD', 'NEUTRAL'), 5,
                    'failsafe on the bad quaternion')
    level, values = watch.diags[-1]
    assert level != adapters.LEVELS['OK'] and why in values['reason'], values
    mode['bad'] = False
    watch.wait_diag(lambda level, v: v['failsafe_state'] == 'OK', 5, 'recovery')
    assert _finite_within_limits(watch.elevons) and ctl.sigint() == 0


def _set(probe, client, parameters):
    request = SetParameters.Request(parameters=parameters)
    future = client.call_async(request)
    probe.wait_until(future.done, 10, 'set_parameters')
    return future.result().results[0]


def _param(name, value):
    return Parameter(name, value=value).to_parameter_msg()


def test_parameter_sets_are_checked_whatever_the_law(cleanup):
    """Law dsmc: de_filter_pole 1.0 refused; law lqr: three sliding poles 3.0 refused; ''."""
    probe, watch, ctl = _start(cleanup, 74)
    client = probe.node.create_client(SetParameters, '/controller/set_parameters')
    assert client.wait_for_service(timeout_sec=10.0)
    assert _set(probe, client, [_param('law', 'dsmc')]).successful
    result = _set(probe, client, [_param('de_filter_pole', 1.0)])
    assert not result.successful and 'de_filter_pole' in result.reason, result.reason
    assert _set(probe, client, [_param('law', 'lqr')]).successful
    result = _set(probe, client, [_param('sliding_poles', [3.0, 3.0, 3.0])])
    assert not result.successful and 'pole' in result.reason, result.reason
    result = _set(probe, client, [ParameterMsg(name='', value=_param('eps', 1.0).value)])
    assert not result.successful and result.reason, result.reason
    # A valid set is still accepted afterwards.
    assert _set(probe, client, [_param('law', 'dsmc-de')]).successful
    assert ctl.alive() and ctl.sigint() == 0


# --- seeded fuzz ----------------------------------------------------------------------

FUZZ_BATCHES = 2000  # hypothesis examples
FUZZ_BATCH = 5  # messages per example (the controller's readers keep the last 10)
FUZZ_PAUSE_S = 0.004  # after each example: about 1000 messages/s

floats = st.floats(allow_nan=True, allow_infinity=True)
small = st.floats(-2.0, 2.0)
int32 = st.integers(-2**31, INT32_MAX)
uint32 = st.integers(0, UINT32_MAX)


@st.composite
def hostile_imu(draw, now_ns):
    """Draw an Imu: hostile stamp and/or orientation, or (a quarter of the time) a good one."""
    kind = draw(st.sampled_from(['good', 'stamp', 'quaternion', 'both']))
    roll = draw(st.floats(-60.0, 60.0))
    msg = adapters.attitude_to_imu(roll, draw(st.floats(-180.0, 180.0)), now_ns())
    if kind in ('stamp', 'both'):
        sec = draw(st.one_of(int32, st.sampled_from([-5, -1, 0, INT32_MAX]),
                             st.integers(-3, 3).map(lambda d: now_ns() // 10**9 + d)))
        msg.header.stamp = Time(sec=sec, nanosec=draw(uint32))
    if kind in ('quaternion', 'both'):
        o = msg.orientation
        o.x, o.y, o.z, o.w = draw(st.one_of(
            st.tuples(floats, floats, floats, floats),
            st.tuples(small, small, small, small),
            st.sampled_from([(1e308, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 0.0),
                             (5e-324, 0.0, 0.0, 5e-324), (-1e308, 1e308, -1e308, 1e308)])))
    return msg


reference = st.one_of(floats, st.floats(-1.0, 1.0), st.sampled_from([1e300, -1e300, 1e6]))


def test_seeded_fuzz_never_gets_a_bad_command_out_of_the_controller(cleanup):
    """1e4 hostile Imu and reference messages: commands finite, within limits; node alive."""
    probe, watch, ctl = _start(cleanup, 75, trigger='imu', imu_qos='reliable')
    sent = {'imu': 0, 'ref': 0}

    @seed(15035)
    @settings(max_examples=FUZZ_BATCHES, derandomize=True, database=None, deadline=None,
              suppress_health_check=list(HealthCheck), phases=[hypothesis.Phase.generate])
    @given(st.lists(st.one_of(hostile_imu(watch.now_ns),
                              st.tuples(st.sampled_from(['roll', 'heading']), reference)),
                    min_size=FUZZ_BATCH, max_size=FUZZ_BATCH))
    def publish(batch):
        for item in batch:
            if isinstance(item, Imu):
                watch.imu.publish(item)
                sent['imu'] += 1
            else:
                (watch.roll if item[0] == 'roll' else watch.heading).publish(
                    Float64(data=item[1]))
                sent['ref'] += 1
        probe.spin_for(FUZZ_PAUSE_S)

    publish()
    assert sent['imu'] + sent['ref'] >= 10_000
    # Then good samples: the controller is alive, answers each and is OK again.
    watch.roll.publish(Float64(data=0.0))
    watch.heading.publish(Float64(data=0.0))
    probe.spin_for(1.5)  # longer than the 1 s future window of the fuzzed stamps
    last = [watch.good_imu(3.0) for _ in range(10)]
    probe.wait_until(lambda: set(last) <= {e[0] for e in watch.elevons}, 20,
                     'commands for the good samples after the fuzz')
    watch.wait_diag(lambda level, v: v['failsafe_state'] == 'OK', 10, 'OK after the fuzz')
    values = watch.value
    # The hostile ones reached the controller and were refused (3/4 of the Imus are
    # hostile; some are lost to the readers' depth when the controller lags).
    assert int(values('imu_dropped')) > sent['imu'] // 10
    assert int(values('roll_reference_dropped')) + int(values('heading_reference_dropped')) > 0
    assert int(values('callback_errors')) == 0
    assert len(watch.elevons) > 100
    assert _finite_within_limits(watch.elevons)
    assert all(0 <= sec <= INT32_MAX and 0 <= ns < 10**9 for sec, ns in watch.raw_stamps)
    assert ctl.alive() and ctl.sigint() == 0

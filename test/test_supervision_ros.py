"""The controller's supervision on a live node: clock jumps and a silent clock (issues 16, 18).

Domains 90-91. The probe is the simulator: it publishes /clock and Imu samples stamped
on that clock, the controller runs on sim time and steps on each Imu.
"""

from __future__ import annotations

import time

import pytest

pytestmark = pytest.mark.ros
pytest.importorskip('rclpy', reason='rclpy (ros-rclpy) not installed')

from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402, I100
from msg_adapters import ros as adapters  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402
from sensor_msgs.msg import Imu, JointState  # noqa: E402
from support.ros import NodeProcess, Probe  # noqa: E402

RELIABLE = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE)
S = 1_000_000_000
TAU_NS = S // 5


class SimProbe:
    """Publish /clock and Imu in step; record elevons and diagnostics with receipt times."""

    def __init__(self, domain_id: int):
        self.probe = Probe(domain_id)
        node = self.probe.node
        self.clock = node.create_publisher(Clock, '/clock', RELIABLE)
        self.imu = node.create_publisher(Imu, 'imu', RELIABLE)
        self.elevons, self.diags = [], []
        node.create_subscription(JointState, 'elevons', lambda m: self.elevons.append(
            (time.monotonic(), adapters.stamp_to_ns(m.header.stamp))), RELIABLE)
        node.create_subscription(DiagnosticArray, '/diagnostics', lambda m: self.diags.append(
            (time.monotonic(), m.status[0].level, m.status[0].message,
             adapters.diagnostic_values(m))), RELIABLE)

    def step(self, t_ns: int, wait: bool = True) -> None:
        """Publish the clock at ``t_ns``, then an Imu stamped ``t_ns``; wait for its elevons."""
        from builtin_interfaces.msg import Time
        n = len(self.elevons)
        self.clock.publish(Clock(clock=Time(sec=t_ns // S, nanosec=t_ns % S)))
        self.probe.spin_for(0.01)
        self.imu.publish(adapters.attitude_to_imu(3.0, 0.0, t_ns))
        if wait:
            self.probe.wait_until(lambda: len(self.elevons) > n, 5, f'elevons at {t_ns}')

    def last_diag_after(self, t_mono: float):
        return [d for d in self.diags if d[0] >= t_mono]


def _controller(domain_id: int) -> NodeProcess:
    return NodeProcess('controller', domain_id, {
        'use_sim_time': True, 'trigger': 'imu', 'state_timeout_s': 0.5, 'hold_s': 1.0,
        'reference_timeout_s': 0.0})


@pytest.fixture
def sim(cleanup):
    def make(domain_id):
        probe = SimProbe(domain_id)
        cleanup.append(probe.probe)
        ctl = _controller(domain_id)
        cleanup.append(ctl)
        node = probe.probe.node
        probe.probe.wait_until(lambda: probe.imu.get_subscription_count() > 0
                               and probe.clock.get_subscription_count() > 0
                               and node.count_publishers('elevons') > 0
                               and node.count_publishers('/diagnostics') > 0, 30,
                               'controller matched')
        t = 100 * S - 10 * TAU_NS
        while not probe.elevons:  # the first samples may go before the clock is known
            assert t < 100 * S, 'no elevons on the first ten samples'
            probe.step(t, wait=False)
            probe.probe.spin_for(0.3)
            t += TAU_NS
        return probe, ctl
    return make


def test_clock_jumping_back_20_s_holds_within_one_sample_and_recovers(sim):
    probe, ctl = sim(90)
    t = 100 * S
    for _ in range(15):
        probe.step(t)
        t += TAU_NS
    probe.probe.wait_until(lambda: probe.diags and probe.diags[-1][3]['failsafe_state']
                           == 'OK', 5, 'OK before the jump')
    t_jump = time.monotonic()
    t -= TAU_NS + 20 * S  # 20 s before the last sample
    probe.step(t)  # the first sample on the new timeline
    probe.probe.wait_until(lambda: any(d[3]['failsafe_state'] == 'HOLD'
                                       for d in probe.last_diag_after(t_jump)), 2,
                           'HOLD after the jump')
    hold = next(d for d in probe.last_diag_after(t_jump) if d[3]['failsafe_state'] == 'HOLD')
    assert 'clock went back 20.00 s' in hold[3]['reason'], hold
    assert hold[1] == adapters.LEVELS['ERROR'] and hold[3]['clock_jumps_back'] == '1'
    # Judged on the jump's own sample: before the next one is sent.
    for _ in range(3):
        t += TAU_NS
        probe.step(t)
    probe.probe.wait_until(lambda: probe.diags[-1][3]['failsafe_state'] == 'OK', 2,
                           'recovery on fresh samples')
    assert probe.diags[-1][1] == adapters.LEVELS['OK']
    assert ctl.sigint() == 0


def test_a_stopped_clock_turns_diagnostics_to_warn_within_1_s(sim):
    probe, ctl = sim(91)
    t = 100 * S
    for _ in range(15):
        probe.step(t)
        t += TAU_NS
    probe.probe.wait_until(lambda: probe.diags and probe.diags[-1][3]['failsafe_state']
                           == 'OK', 5, 'OK before the stop')
    t_stop = probe.elevons[-1][0]  # the last command before the clock stops
    waited = probe.probe.wait_until(
        lambda: any(d[1] == adapters.LEVELS['WARN'] for d in probe.last_diag_after(t_stop)),
        4, 'WARN on a silent clock')
    warn = next(d for d in probe.last_diag_after(t_stop) if d[1] == adapters.LEVELS['WARN'])
    assert warn[0] - t_stop < 1.0, warn
    assert 'no command for' in warn[2]
    probe.probe.spin_for(max(0.0, 4.0 - waited))
    after = probe.last_diag_after(t_stop)
    # Never OK once silent: the step of the last command may still send its OK report
    # after that command (elevons go first), so from the first WARN on.
    silent = [d for d in after if d[0] >= warn[0]]
    assert not any(d[1] == adapters.LEVELS['OK'] for d in silent), silent
    assert after[-1][1] == adapters.LEVELS['ERROR']  # 4 s: past command_gap_error_s (2 s)
    probe.step(t)  # the clock runs again
    probe.probe.wait_until(lambda: probe.diags[-1][1] == adapters.LEVELS['OK'], 3, 'OK again')
    assert ctl.sigint() == 0

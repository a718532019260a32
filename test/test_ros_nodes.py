"""Topic-level integration tests: the nodes as separate processes over real DDS.

Domains 20-29 of this helper's range (10-49), one per test.
"""

import math

import numpy as np
import pytest

rclpy = pytest.importorskip('rclpy', reason='rclpy (ros-rclpy) not installed')

from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402, I100
from msg_adapters import ros as adapters  # noqa: E402
from p15035_autopilot.params import tables as P  # noqa: E402
from rcl_interfaces.srv import SetParameters  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from sensor_msgs.msg import Imu, JointState  # noqa: E402
from std_msgs.msg import Float64  # noqa: E402
from support.ros import NodeProcess, Probe  # noqa: E402

# ros: starts rclpy nodes or DDS participants; slow: takes more than about 20 s
pytestmark = [pytest.mark.ros, pytest.mark.slow]

RELIABLE = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE)
TAU = 0.2


def test_lockstep_main_job_matches_simulate_and_records_mcap(tmp_path):
    """Main job over 300 steps: MCAP, figures, equality <= 1e-9 deg, clean SIGINT exit."""
    from mcap.reader import make_reader
    from p15035_autopilot.runners import closed_loop

    m = closed_loop.run(tmp_path, steps=300, domain_id=20, timeout_s=90.0)
    assert m['failed'] == []
    assert m['steps_recorded_imu'] == m['steps_recorded_elevons'] == 300
    assert m['max_abs_lockstep_difference_phi_deg'] <= 1e-9
    assert m['max_abs_lockstep_difference_dD_deg'] <= 1e-9
    assert m['exit_codes'] == {'recorder': 0, 'plant_sim': 0, 'reference': 0, 'controller': 0}
    assert m['left_running'] == []
    # MR-SMC tracks its reference model to rounding; the surfaces stay inside the limits.
    assert m['max_abs_tracking_error_deg'] < 1e-9
    assert 5.0 < m['max_abs_dD_deg'] <= 2 * 25.0
    assert m['wall_time_s'] < m['simulated_time_s']  # faster than real time
    for fig in m['figures']:
        assert (tmp_path / fig.split('/')[-1]).stat().st_size > 10_000

    with open(m['mcap'], 'rb') as f:
        summary = make_reader(f).get_summary()
    topics = {c.topic: c for c in summary.channels.values()}
    for topic in ('/imu', '/elevons', '/roll_reference', '/sliding_surface', '/diagnostics',
                  '/clock', '/elevon_difference'):
        assert topics[topic].message_encoding == 'cdr'
        assert summary.schemas[topics[topic].schema_id].encoding == 'ros2msg'

    # The recorder node's bag: rosbag2 layout, offered QoS on every topic, log time on sim
    # time from 0 to plant_sim's closing tick (300 steps * 0.2 s = 60 s).
    rosbag2 = pytest.importorskip('rosbags.rosbag2', reason='rosbags not installed')
    with rosbag2.Reader(tmp_path / 'bag') as reader:
        assert all(c.ext.offered_qos_profiles for c in reader.connections), [
            c.topic for c in reader.connections if not c.ext.offered_qos_profiles]
        assert {'/imu', '/elevons', '/clock'} <= {c.topic for c in reader.connections}
        assert reader.start_time == 0
        assert abs(reader.duration - 300 * 200_000_000) <= 1  # rosbags: end exclusive (+1 ns)

    # Every output the controller publishes carries the stamp of the imu it answers.
    from p15035_autopilot.runners.recording import read_topics
    stamps: dict[str, list[int]] = {}
    for topic, _, msg in read_topics(m['mcap']):
        if hasattr(msg, 'header'):
            stamps.setdefault(topic, []).append(adapters.stamp_to_ns(msg.header.stamp))
    imu_stamps = stamps['/imu'][:300]
    for topic in ('/elevons', '/elevon_difference', '/sliding_surface', '/reference_model_roll'):
        assert stamps[topic][:300] == imu_stamps, topic

    # A positive roll reference turns the aircraft right: ENU yaw decreases.
    rec = closed_loop.load_recording(tmp_path / 'bag', 300)
    yaw = np.array([adapters.psi_deg_to_enu_yaw(p) for p in rec.psi])
    assert np.all(rec.roll_command[:50] > 0) and rec.phi[45] > 9.0
    assert yaw[49] < yaw[0] - math.radians(5.0)


def _nominal_simulation(steps, x0):
    """``p15035 simulate`` with the controller's and plant_sim's default parameters."""
    from p15035_autopilot.params.tables import autopilot_config, defaults, plant_options
    from p15035_autopilot.sim.simulation import simulate

    config = autopilot_config(defaults('controller'))
    return simulate(config, steps=steps, x0=x0, plant=plant_options(defaults('plant_sim')))


def test_real_time_regulation_applies_each_command_within_the_sample(cleanup):
    """DSMC regulation from x0 = (10, 0, 0, 0) in wall time, sample for sample as simulate.

    plant_sim starts sampling once both the controller and the probe read imu, so the
    probe sees every sample from k = 0. plant_sim applies, at each tick, the latest
    command it has: a command that missed its sample would be applied one sample
    late and the roll would leave the offline trajectory.
    """
    steps, x0 = 40, [10.0, 0.0, 0.0, 0.0]
    probe = Probe(21)
    cleanup.append(probe)
    imu, elevons = [], []
    probe.node.create_subscription(
        Imu, 'imu', lambda m: imu.append((probe.node.get_clock().now().nanoseconds,
                                          adapters.stamp_to_ns(m.header.stamp),
                                          adapters.imu_to_attitude(m)[0])), RELIABLE)
    elevons_sub = probe.node.create_subscription(
        JointState, 'elevons', lambda m: elevons.append(
            (probe.node.get_clock().now().nanoseconds, adapters.stamp_to_ns(m.header.stamp),
             *adapters.joint_state_to_elevons(m))), RELIABLE)
    ctl = NodeProcess('controller', 21, {'trigger': 'imu', 'imu_qos': 'reliable'})
    cleanup.append(ctl)
    probe.wait_until(lambda: elevons_sub.get_publisher_count() >= 1, 30, 'controller matched')
    plant = NodeProcess('plant_sim', 21, {'x0': x0, 'min_imu_subscribers': 2})
    cleanup.append(plant)

    def commands_for_samples():
        stamps = {stamp for _, stamp, _ in imu[:steps]}
        return sum(stamp in stamps for _, stamp, _, _ in elevons)

    # Neutral commands before the first sample (no state yet) carry other stamps.
    probe.wait_until(lambda: len(imu) >= steps and commands_for_samples() >= steps,
                     30 + 3 * steps * TAU, f'{steps} imu samples and their commands')

    sim = _nominal_simulation(steps, x0)
    phi = np.array([s[2] for s in imu[:steps]])
    assert phi[0] == pytest.approx(0.177 * 10.0, abs=0.01)  # y(0): no sample was missed
    assert np.max(np.abs(phi - sim.phi)) <= 1e-9
    assert np.max(np.abs(phi)) < 3.5 and np.max(np.abs(phi[28:])) < 0.1  # regulated
    received = {stamp: t for t, stamp, _ in imu[:steps]}
    latency_s = [(t - received[stamp]) * 1e-9 for t, stamp, _, _ in elevons
                 if stamp in received]
    assert len(latency_s) == steps  # one command per sample, stamped with its state
    assert max(latency_s) < TAU  # each back before the next tick
    dD = np.array([left - right for _, stamp, left, right in elevons if stamp in received])
    assert np.max(np.abs(dD - sim.dD)) <= 1e-9
    assert all(math.isfinite(v) and abs(v) <= 25.0 for e in elevons for v in e[2:])
    assert plant.sigint() == 0 and ctl.sigint() == 0


class Recorder:
    """Elevons and step diagnostics seen by the probe, by stamp [s] (the controller's clock).

    Without sim time the controller stamps both with its wall clock at the step (a
    timer step, or the Imu stamp on an imu step): durations between stamps are the
    controller's own, whatever the delivery delays under load.
    """

    def __init__(self, probe):
        self.probe, self.elevons, self.diags = probe, [], []
        probe.node.create_subscription(JointState, 'elevons', self._on_elevons, RELIABLE)
        probe.node.create_subscription(DiagnosticArray, '/diagnostics', self._on_diag, RELIABLE)

    def now(self):
        return self.probe.node.get_clock().now().nanoseconds * 1e-9

    def _on_elevons(self, msg):
        self.elevons.append((adapters.stamp_to_ns(msg.header.stamp) * 1e-9,
                             *adapters.joint_state_to_elevons(msg)))

    def _on_diag(self, msg):
        # Sent on each change of failsafe state, reason or law (and about once a second).
        self.diags.append((adapters.stamp_to_ns(msg.header.stamp) * 1e-9, msg.status[0].level,
                           adapters.diagnostic_values(msg)))

    def dD_before(self, t_s):
        """Return the last command dD [deg] stamped before ``t_s``."""
        return next(left - right for stamp, left, right in reversed(self.elevons)
                    if stamp < t_s)

    def state(self):
        return self.diags[-1][2]['failsafe_state'] if self.diags else None

    def first(self, state, after):
        return next(d for d in self.diags if d[0] >= after and d[2]['failsafe_state'] == state)


def _set(probe, client, **params):
    """Set ``params``; a "busy" answer (the controller's change budget) is sent again."""
    request = SetParameters.Request(
        parameters=[Parameter(k, value=v).to_parameter_msg() for k, v in params.items()])
    for _ in range(20):
        future = client.call_async(request)
        probe.wait_until(future.done, 5, 'set_parameters')
        result = future.result().results[0]
        if not result.reason.startswith(('busy:', 'designing:')):
            return result
        probe.spin_for(0.3)
    return result


def test_controller_failsafe_recovery_and_validated_parameters(cleanup):
    """Check failsafes, recovery, validated parameters and SIGINT on a live controller.

    Stale state: hold, then neutral within 2 samples after hold_s; recovery; bad
    inputs; refused and accepted parameter sets; SIGINT exit 0.
    """
    probe = Probe(22)
    cleanup.append(probe)
    rec = Recorder(probe)
    mode = {'imu': 'good'}
    pub = probe.node.create_publisher(Imu, 'imu', RELIABLE)
    ref_pub = probe.node.create_publisher(Float64, 'roll_reference', RELIABLE)

    def publish_imu():
        if mode['imu'] == 'off':
            return
        msg = adapters.attitude_to_imu(5.0, 0.0, probe.node.get_clock().now().nanoseconds)
        if mode['imu'] == 'nan':
            msg.orientation.x = math.nan
        pub.publish(msg)

    probe.node.create_timer(0.05, publish_imu)
    hold_s, timeout_s = 0.6, 0.3
    ctl = NodeProcess('controller', 22, {'state_timeout_s': timeout_s, 'hold_s': hold_s})
    cleanup.append(ctl)
    probe.wait_until(lambda: rec.state() == 'OK', 20, 'controller OK')
    probe.spin_for(1.0)
    assert rec.dD_before(math.inf) < -0.1  # rolled right by 5 deg: the law rolls back left

    # Stale state: hold the last good command, then neutral.
    mode['imu'] = 'off'
    t_off = rec.now()
    probe.wait_until(lambda: rec.state() == 'NEUTRAL', 4, 'NEUTRAL')
    t_hold = rec.first('HOLD', t_off)
    t_neutral = rec.first('NEUTRAL', t_off)
    assert t_hold[0] - t_off <= timeout_s + 2 * TAU + 0.05
    assert hold_s <= t_neutral[0] - t_hold[0] <= hold_s + 2 * TAU
    held = [left - right for stamp, left, right in rec.elevons
            if t_hold[0] <= stamp < t_neutral[0]]
    assert len(held) >= 2 and all(dD == rec.dD_before(t_hold[0]) for dD in held)
    held_diags = [d for d in rec.diags if t_hold[0] <= d[0] < t_neutral[0]]
    assert held_diags and all(d[1] == adapters.LEVELS['ERROR'] and 'old' in d[2]['reason']
                              for d in held_diags)
    assert t_neutral[1] == adapters.LEVELS['ERROR'] and float(t_neutral[2]['dD_deg']) == 0.0
    n = len(rec.elevons)
    probe.wait_until(lambda: len(rec.elevons) >= n + 2, 5, 'neutral commands')
    after = [e for e in rec.elevons if e[0] >= t_neutral[0]]
    assert after and all(e[1] == 0.0 and e[2] == 0.0 for e in after)

    # Good data returns: estimator reset, law resumes.
    mode['imu'] = 'good'
    t_on = rec.now()
    probe.wait_until(lambda: rec.state() == 'OK', 5, 'recovery')
    assert rec.first('OK', t_on)[0] - t_on < 2 * TAU + 0.2
    assert rec.diags[-1][1] == adapters.LEVELS['OK']

    # Non-finite quaternion, then an out-of-limit reference.
    mode['imu'] = 'nan'
    probe.wait_until(lambda: rec.state() == 'HOLD' and 'finite' in rec.diags[-1][2]['reason'],
                     5, 'HOLD on a NaN quaternion')
    mode['imu'] = 'good'
    probe.wait_until(lambda: rec.state() == 'OK', 5, 'recovery')
    ref_pub.publish(Float64(data=math.radians(50.0)))
    probe.wait_until(lambda: 'reference' in rec.diags[-1][2]['reason'], 5, 'bad reference')
    ref_pub.publish(Float64(data=0.0))
    probe.wait_until(lambda: rec.state() == 'OK', 5, 'recovery')
    assert t_on < rec.now()

    # Parameters: refused sets keep the design; an accepted one re-designs the law.
    client = probe.node.create_client(SetParameters, '/controller/set_parameters')
    assert client.wait_for_service(timeout_sec=5.0)
    refused = _set(probe, client, q_per_s=10.0)
    assert not refused.successful and '1 - q' in refused.reason
    for bad, why in (({'sliding_poles': [1.5, 0.5, 0.5]}, '-1 < sliding_poles < 1'),
                     ({'eps': 0.0}, 'eps'), ({'reference_poles': [0.5, 0.5, 0.5]}, 'pole'),
                     ({'elevon_limit_deg': -1.0}, 'range'), ({'law': 'pid-xyz'}, 'law')):
        result = _set(probe, client, **bad)
        assert not result.successful and why in result.reason.lower(), (bad, result.reason)
    n = len(rec.elevons)
    probe.wait_until(lambda: len(rec.elevons) >= n + 3, 5, 'still running')
    default_law = P.CONTROLLER['law'].default
    assert rec.diags[-1][2]['law'] == default_law and rec.state() == 'OK' and ctl.alive()
    unknown = _set(probe, client, no_such_param_deg=1.0)
    assert not unknown.successful and 'no_such_param_deg' in unknown.reason, unknown.reason
    # Every law of the table can be selected and tuned at run time (pid, lqr too).
    assert _set(probe, client, law='pid').successful
    probe.wait_until(lambda: rec.diags[-1][2]['law'] == 'pid', 5, 're-design to pid')
    assert _set(probe, client, pid_kp_s=0.12).successful
    refused = _set(probe, client, pid_time_constant_s=0.0)
    assert not refused.successful and refused.reason, refused.reason
    accepted = _set(probe, client, law='mrsmc')
    assert accepted.successful
    probe.wait_until(lambda: rec.diags[-1][2]['law'] == 'mrsmc', 5, 're-design')
    probe.spin_for(0.5)
    assert rec.state() == 'OK'

    assert all(math.isfinite(v) and abs(v) <= 25.0 for e in rec.elevons for v in e[1:])
    assert ctl.sigint() == 0


def test_plant_sim_does_not_apply_non_finite_or_stale_commands(cleanup):
    """Leave the plant at rest on NaN elevons; roll right on dD > 0; then go stale."""
    probe = Probe(23)
    cleanup.append(probe)
    phis = []
    probe.node.create_subscription(
        Imu, 'imu', lambda m: phis.append(adapters.imu_to_attitude(m)[0]), RELIABLE)
    pub = probe.node.create_publisher(JointState, 'elevons', RELIABLE)
    command = {'value': (math.nan, 0.0)}

    def publish():
        if command['value'] is None:
            return
        msg = adapters.elevons_to_joint_state(0.0, 0.0, 0)
        msg.position = [math.radians(v) for v in command['value']]
        pub.publish(msg)

    probe.node.create_timer(0.05, publish)
    plant = NodeProcess('plant_sim', 23, {'command_timeout_s': 0.3})
    cleanup.append(plant)
    probe.wait_until(lambda: len(phis) >= 6, 15, 'imu')
    assert all(p == 0.0 for p in phis)
    command['value'] = (1.0, -1.0)
    n = len(phis)
    probe.wait_until(lambda: len(phis) >= n + 5, 3, 'imu')
    assert phis[-1] > 0.1
    command['value'] = None
    probe.spin_for(0.8)
    assert plant.sigint() == 0
    log = plant.output()
    assert 'not finite' in log and 'not applied (dD = 0)' in log

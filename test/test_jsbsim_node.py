"""jsbsim_sim over real DDS: the flight demo in lockstep, and the topic frames in real time.

Domains 75-76, one per test. Run isolated: unshare -n (see the helper brief).
"""

import math

import numpy as np
import pytest

rclpy = pytest.importorskip('rclpy', reason='rclpy (ros-rclpy) not installed')
pytest.importorskip('jsbsim', reason='the flight needs the jsbsim package')
pytest.importorskip('nav_msgs', reason='jsbsim_sim publishes nav_msgs/Odometry')

from msg_adapters import ros as adapters  # noqa: E402, I100
from nav_msgs.msg import Odometry  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from sensor_msgs.msg import Imu, JointState  # noqa: E402
from support.ros import NodeProcess, Probe  # noqa: E402

# ros: starts rclpy nodes or DDS participants; slow: takes more than about 20 s
pytestmark = [pytest.mark.ros, pytest.mark.slow]

RELIABLE = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE)


def test_flight_demo_matches_the_offline_flight(tmp_path):
    """Three processes, lockstep: ROS equals p15035 fly to 1e-6 deg; MCAP; clean exit."""
    from mcap.reader import make_reader
    from p15035_autopilot.runners import flight_demo
    from p15035_autopilot.flight.aircraft import find_aircraft
    from p15035_autopilot.flight.fly import write_prior

    model = write_prior(find_aircraft('x8'), tmp_path / 'prior.yaml')
    m = flight_demo.run(tmp_path, str(model), steps=60, domain_id=75, turbulence='light',
                        law='pid', timeout_s=120.0)
    assert m['failed'] == []
    assert m['steps_recorded_imu'] == m['steps_recorded_elevons'] == 60
    assert m['max_abs_difference_to_offline_phi_deg'] <= 1e-6
    assert m['max_abs_difference_to_offline_dD_deg'] <= 1e-6
    assert m['exit_codes'] == {'reference': 0, 'controller': 0, 'jsbsim_sim': 0}
    assert m['left_running'] == []
    assert m['altitude_band_m'] < 10.0
    with open(m['mcap'], 'rb') as f:
        summary = make_reader(f).get_summary()
    counts = {c.topic: summary.statistics.channel_message_counts.get(i, 0)
              for i, c in summary.channels.items()}
    assert counts['/odom'] == counts['/imu'] == 60


def test_real_time_topics_are_enu_flu(tmp_path):
    """Positive dD: roll right (FLU roll > 0), turn right (ENU yaw falls), odometry moves north."""
    sim = NodeProcess('jsbsim_sim', 76, {'rate_hz': 10.0, 'min_imu_subscribers': 1},
                      log_dir=tmp_path)
    probe = Probe(76)
    try:
        imus, odoms = [], []
        probe.node.create_subscription(Imu, 'imu', imus.append, RELIABLE)
        probe.node.create_subscription(Odometry, 'odom', odoms.append, RELIABLE)
        pub = probe.node.create_publisher(JointState, 'elevons', RELIABLE)
        probe.wait_until(lambda: len(imus) >= 3, 30.0, 'first imu samples')
        start = len(imus)

        def command():
            now = probe.node.get_clock().now().nanoseconds
            pub.publish(adapters.elevons_to_joint_state(2.0, -2.0, now))   # dD = 4 deg

        probe.node.create_timer(0.05, command)
        probe.wait_until(lambda: len(imus) >= start + 15, 30.0, '15 more imu samples')
        roll, psi = zip(*(adapters.imu_to_attitude(m) for m in imus[start:]))
        assert roll[-1] > roll[0] + 1.0 and roll[-1] > 0
        assert psi[-1] > psi[0]                                          # clockwise

        def enu_yaw(m):
            q = m.orientation
            return math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))

        assert enu_yaw(imus[-1]) < enu_yaw(imus[start])                  # ENU yaw falls
        rates = [m.angular_velocity.x for m in imus[start:start + 5]]
        assert max(rates) > 0.02                                         # FLU roll rate > 0
        y = [o.pose.pose.position.y for o in odoms]
        assert y[-1] > y[0] + 10.0                                       # flying north (ENU y)
        speed = odoms[-1].twist.twist.linear
        assert speed.x == pytest.approx(18.0, abs=1.0)                   # body forward speed
        assert abs(odoms[-1].pose.pose.position.z - 150.0) < 5.0
        diffs = np.diff([adapters.stamp_to_ns(m.header.stamp) for m in imus[start:]]) * 1e-9
        assert np.median(diffs) == pytest.approx(0.1, abs=0.02)         # rate_hz = 10
    finally:
        probe.close()
        assert sim.sigint() == 0

"""ROS 2 conventions of the nodes: namespaces, descriptors, start-up lines, reference timeout.

Domains 67-69, one per test.
"""

import math

import pytest

rclpy = pytest.importorskip('rclpy', reason='rclpy (ros-rclpy) not installed')

from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402, I100
from msg_adapters import ros as adapters  # noqa: E402
from p15035_autopilot.runners.processes import Child, executable, ros_environment  # noqa
from rcl_interfaces.srv import DescribeParameters  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from sensor_msgs.msg import Imu  # noqa: E402
from std_msgs.msg import Float64  # noqa: E402
from support.ros import Probe  # noqa: E402

# ros: starts rclpy nodes or DDS participants
pytestmark = pytest.mark.ros

RELIABLE = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE)


@pytest.fixture
def items():
    """Close probes and stop children registered in the list, whatever happens."""
    registered = []
    yield registered
    for item in reversed(registered):
        if isinstance(item, Child):
            item.stop()
        else:
            item.close()


def _controller(domain_id, *args):
    return Child([executable('controller'), '--ros-args', '-p', 'autostart:=true', *args],
                 name='controller',
                 env=ros_environment(domain_id))


def test_namespaced_controller_describes_all_laws_and_names_its_diagnostics(items):
    """In /wing1: descriptor lists the five laws; status name is the fully qualified name."""
    probe = Probe(67)
    items.append(probe)
    diags = []
    probe.node.create_subscription(DiagnosticArray, '/diagnostics',
                                   lambda m: diags.append(m.status[0]), RELIABLE)
    ctl = _controller(67, '-r', '__ns:=/wing1')
    items.append(ctl)
    client = probe.node.create_client(DescribeParameters, '/wing1/controller/describe_parameters')
    probe.wait_until(lambda: client.service_is_ready() and diags, 30, 'controller up')
    future = client.call_async(DescribeParameters.Request(names=['law', 'reference_timeout_s']))
    probe.wait_until(future.done, 10, 'describe_parameters')
    law, timeout = future.result().descriptors
    from p15035_autopilot.control.autopilot import LAWS
    assert law.additional_constraints == 'one of ' + ', '.join(LAWS)
    assert {'dsmc', 'mrsmc', 'dsmc-de', 'pid', 'lqr'} <= set(LAWS)
    assert timeout.floating_point_range[0].from_value == 0.0 and timeout.description.endswith(
        '[s]')
    assert diags[-1].name == '/wing1/controller: lateral autopilot'
    assert diags[-1].hardware_id == '/wing1/controller'
    info = [line for line in ctl.output().splitlines() if '[INFO]' in line]
    assert info and 'law dsmc' in info[0] and '/wing1/imu [best_effort' in info[0], info
    assert ctl.stop() == 0


def test_expired_reference_flies_wings_level_with_a_warning(items):
    """A reference older than reference_timeout_s: roll reference 0 and diagnostics WARN."""
    probe = Probe(68)
    items.append(probe)
    diags = []
    probe.node.create_subscription(
        DiagnosticArray, '/diagnostics',
        lambda m: diags.append((m.status[0].level, adapters.diagnostic_values(m))), RELIABLE)
    imu = probe.node.create_publisher(Imu, 'imu', RELIABLE)
    ref = probe.node.create_publisher(Float64, 'roll_reference', RELIABLE)
    probe.node.create_timer(0.05, lambda: imu.publish(adapters.attitude_to_imu(
        0.0, 0.0, probe.node.get_clock().now().nanoseconds)))
    timeout_s = 0.6
    ctl = _controller(68, '-p', f'reference_timeout_s:={timeout_s}')
    items.append(ctl)
    probe.wait_until(lambda: diags and diags[-1][1].get('failsafe_state') == 'OK', 30, 'OK')
    sending = {'on': True}
    probe.node.create_timer(0.1, lambda: sending['on'] and ref.publish(
        adapters.deg_to_float64(10.0)))

    def last_ref():
        return float(diags[-1][1].get('roll_reference_deg', 'nan'))
    probe.wait_until(lambda: last_ref() == pytest.approx(10.0), 10, 'reference in use')
    assert diags[-1][0] == adapters.LEVELS['OK'] and diags[-1][1]['reference'] == 'ok'
    sending['on'] = False
    t0 = probe.node.get_clock().now().nanoseconds
    probe.wait_until(lambda: diags[-1][1].get('reference') == 'expired: wings level', 10,
                     'reference expired')
    waited_s = (probe.node.get_clock().now().nanoseconds - t0) * 1e-9
    assert timeout_s - 0.15 <= waited_s <= timeout_s + 1.0 + 0.5  # + diagnostics period
    probe.spin_for(0.5)
    level, values = diags[-1]
    assert level == adapters.LEVELS['WARN'] and values['failsafe_state'] == 'OK'
    assert float(values['roll_reference_deg']) == 0.0
    # A fresh reference is used again.
    sending['on'] = True
    probe.wait_until(lambda: diags[-1][1].get('reference') == 'ok' and math.isclose(
        last_ref(), 10.0), 10, 'reference back')
    assert ctl.stop() == 0

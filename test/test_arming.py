"""The MAVLink chain commands only while the controller is active and the vehicle armed.

sim_vehicle (starts disarmed, unsigned link) <-> mavlink_bridge <-> ROS 2 <-> controller
(managed, driven through its lifecycle services). The vehicle's CSV counts the commands
it received at each step, with the machine's monotonic time (shared by the processes).
"""

import csv
import time

from diagnostic_msgs.msg import DiagnosticArray
from lifecycle_msgs.msg import Transition
from lifecycle_msgs.srv import ChangeState
from msg_adapters.ros import diagnostic_values
from p15035_autopilot.mavlink.link import command_refusal, VehicleInfo
from p15035_autopilot.nodes.qos import LOOP_WRITER
import pytest
from sensor_msgs.msg import Imu, JointState
from std_srvs.srv import SetBool
from support.mavlink import bridge, free_udp_port, sim_vehicle
from support.ros import NodeProcess, Probe

pytestmark = [pytest.mark.ros, pytest.mark.slow]

DOMAIN_ID = 124
READY_WITHIN_S = 0.5


@pytest.mark.parametrize('autopilot, base_mode, custom_mode, refusal', [
    (3, 128 | 1, 0, ''),
    (3, 1, 0, 'vehicle disarmed'),
    (3, 129, 10, 'ArduPilot Plane in mode 10, not MANUAL (0)'),  # AUTO
    (12, 129, 6 << 16, ''),
    (12, 129, 1 << 16, 'PX4 in MANUAL, not OFFBOARD'),
    (12, 1, 6 << 16, 'vehicle disarmed'),
    (0, 129, 77, ''),  # another autopilot: armed is enough
])
def test_command_refusal_follows_arming_and_the_companion_mode(
        autopilot, base_mode, custom_mode, refusal):
    vehicle = VehicleInfo(1, 1, autopilot, 1, base_mode, custom_mode)
    assert command_refusal(vehicle) == refusal
    assert command_refusal(vehicle, require_armed=False) == (
        '' if refusal == 'vehicle disarmed' else refusal)
    assert command_refusal(None) == 'no vehicle heartbeat'


def _rows(path):
    with open(path) as f:
        return [(float(r['monotonic_s']), int(r['commands']), int(r['armed']))
                for r in csv.DictReader(f)]


def test_no_command_applied_while_disarmed_or_inactive_then_within_half_a_second(tmp_path):
    port = free_udp_port()
    log = tmp_path / 'vehicle.csv'
    vehicle = sim_vehicle(port, '--disarmed', '--x0', '5,0,0,0', '--log-csv', str(log))
    link = bridge(port, DOMAIN_ID, 'signing:=disabled', 'controller_node:=controller')
    ctl = NodeProcess('controller', DOMAIN_ID, {'autostart': False, 'trigger': 'imu'})
    probe = Probe(DOMAIN_ID)
    node = probe.node
    imu, elevons, bridge_diag = [], [], []
    node.create_subscription(Imu, 'imu', imu.append, 10)
    node.create_subscription(JointState, 'elevons', elevons.append, LOOP_WRITER)
    node.create_subscription(DiagnosticArray, '/diagnostics', lambda m: bridge_diag.extend(
        diagnostic_values(m) for s in m.status if 'mavlink_bridge' in s.name), 10)
    change = node.create_client(ChangeState, '/controller/change_state')
    arm = node.create_client(SetBool, '/mavlink_bridge/arm')

    def call(client, request):
        future = client.call_async(request)
        probe.wait_until(future.done, 30, f'{client.srv_name} answered')
        return future.result()

    def transition(transition_id):
        return call(change, ChangeState.Request(transition=Transition(id=transition_id)))

    try:
        probe.wait_until(lambda: imu and change.service_is_ready() and arm.service_is_ready(),
                         60, 'the link up and the services')
        # Disarmed, controller active: the controller commands, the bridge does not send.
        assert transition(Transition.TRANSITION_CONFIGURE).success
        assert transition(Transition.TRANSITION_ACTIVATE).success
        probe.wait_until(lambda: len(elevons) >= 10, 10, 'controller commands')
        probe.wait_until(lambda: bridge_diag and bridge_diag[-1]['not_commanding']
                         == 'vehicle disarmed', 5, 'the bridge saying why')
        probe.spin_for(1.0)
        # Armed, controller inactive (deactivated: its ramp goes out, and is not sent).
        assert transition(Transition.TRANSITION_DEACTIVATE).success
        assert call(arm, SetBool.Request(data=True)).success
        t_armed = time.monotonic()
        probe.wait_until(lambda: bridge_diag and bridge_diag[-1]['armed'] == 'True'
                         and 'not active' in bridge_diag[-1]['not_commanding'], 5,
                         'armed, controller inactive on the bridge diagnostics')
        probe.spin_for(2.0)
        # Both ready: commands applied within READY_WITHIN_S.
        assert transition(Transition.TRANSITION_ACTIVATE).success
        t_ready = time.monotonic()
        probe.spin_for(2.0)
        assert bridge_diag[-1]['not_commanding'] == ''
    finally:
        probe.close()
        codes = {'controller': ctl.sigint(), 'mavlink_bridge': link.stop(),
                 'sim_vehicle': vehicle.stop()}
    assert codes == dict.fromkeys(codes, 0), (link.output(), vehicle.output())
    rows = _rows(log)
    assert any(t < t_armed and not armed for t, _, armed in rows)
    assert all(n == 0 for t, n, _ in rows if t <= t_ready)  # disarmed, then inactive
    first = next(t for t, n, _ in rows if n > 0)
    # The command reached the vehicle before the step logged at `first`.
    print(f'first command applied by {first - t_ready:.3f} s after both ready')
    assert first - t_ready <= READY_WITHIN_S, first - t_ready
    assert rows[-1][1] >= 8  # and it kept commanding (10 Hz re-sends over ~2 s)

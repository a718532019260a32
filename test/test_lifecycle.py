"""The controller as a managed node, driven through its lifecycle and engage services.

The services are the ones ``ros2 lifecycle`` calls (lifecycle_msgs ChangeState and
GetState on /controller/change_state, /controller/get_state) and ``~/engage``
(std_srvs/SetBool). A probe publishes imu at 5 Hz (roll 5 deg, so the law commands a
non-zero dD) and records what the controller publishes.
"""

import math

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Vector3Stamped
from lifecycle_msgs.msg import Transition
from lifecycle_msgs.srv import ChangeState, GetState
from msg_adapters import ros as adapters
from p15035_autopilot.control.mixer import ElevonMixer
from p15035_autopilot.control.ramp import neutral_ramp, ramp_samples
from p15035_autopilot.nodes.qos import LOOP_WRITER
from p15035_autopilot.params.tables import defaults
import pytest
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from sensor_msgs.msg import Imu, JointState
from std_srvs.srv import SetBool
from support.ros import NodeProcess, Probe

# ros: starts rclpy nodes or DDS participants; slow: takes more than about 20 s
pytestmark = [pytest.mark.ros, pytest.mark.slow]

TAU = 0.2
ROLL_DEG = 5.0
RAMP_S = defaults('controller')['deactivate_ramp_s']


# --- the ramp (pure) ------------------------------------------------------------------

@pytest.mark.parametrize('ramp_s, expected', [(1.0, 5), (0.3, 1), (0.0, 1), (0.4, 2)])
def test_ramp_takes_whole_samples_within_the_ramp_time(ramp_s, expected):
    assert ramp_samples(ramp_s, TAU) == expected
    assert ramp_samples(ramp_s, TAU) * TAU <= max(ramp_s, TAU) + 1e-12


def test_ramp_is_monotone_to_neutral_at_trim():
    mixer = ElevonMixer(limit_deg=25.0, trim_deg=2.0)
    ramp = neutral_ramp(mixer, -8.0, 1.0, TAU)
    dD = [c.dD_deg for c in ramp]
    assert dD == pytest.approx([-6.4, -4.8, -3.2, -1.6, 0.0])
    assert ramp[-1] == mixer.neutral()
    assert all(c.dA_deg == pytest.approx(2.0) for c in ramp)  # pitch trim is kept


def test_ramp_from_a_non_finite_dD_is_neutral_at_once_and_bad_times_are_refused():
    mixer = ElevonMixer(limit_deg=25.0)
    assert neutral_ramp(mixer, math.nan, 1.0, TAU)[-1] == mixer.neutral()
    assert all(c.dD_deg == 0.0 for c in neutral_ramp(mixer, math.inf, 1.0, TAU))
    with pytest.raises(ValueError, match='ramp_s >= 0'):
        ramp_samples(-1.0, TAU)
    with pytest.raises(ValueError, match='tau_s > 0'):
        ramp_samples(1.0, 0.0)


# --- the node -------------------------------------------------------------------------

class Managed:
    """A probe beside a controller process: lifecycle and engage clients, recordings."""

    def __init__(self, domain_id: int, params: dict):
        self.probe = Probe(domain_id)
        node = self.probe.node
        self.ctl = NodeProcess('controller', domain_id,
                               {'autostart': False, 'trigger': 'imu', 'imu_qos': 'reliable',
                                **params})
        self.elevons, self.dD, self.diagnostics, self.sent = [], [], [], []
        node.create_subscription(JointState, 'elevons', lambda m: self.elevons.append(
            (adapters.stamp_to_ns(m.header.stamp), *adapters.joint_state_to_elevons(m))),
            LOOP_WRITER)
        node.create_subscription(Vector3Stamped, 'elevon_difference', lambda m: self.dD.append(
            math.degrees(adapters.stamped_scalar_value(m))), LOOP_WRITER)
        node.create_subscription(DiagnosticArray, '/diagnostics', lambda m: self.diagnostics
                                 .extend(adapters.diagnostic_values(m) | {'message': s.message}
                                         for s in m.status if 'controller' in s.name), 10)
        self.pub_imu = node.create_publisher(Imu, 'imu', LOOP_WRITER)
        self.imu_on = False
        node.create_timer(TAU, self._send_imu)
        self.get_state = node.create_client(GetState, '/controller/get_state')
        self.change_state = node.create_client(ChangeState, '/controller/change_state')
        self.engage_client = node.create_client(SetBool, '/controller/engage')
        self.set_parameters = node.create_client(SetParameters, '/controller/set_parameters')
        self.probe.wait_until(lambda: all(c.service_is_ready() for c in (
            self.get_state, self.change_state, self.engage_client, self.set_parameters)),
            60, 'the controller services')

    def _send_imu(self) -> None:
        if self.imu_on:
            stamp = self.probe.node.get_clock().now().nanoseconds
            self.sent.append(stamp)
            self.pub_imu.publish(adapters.attitude_to_imu(ROLL_DEG, 0.0, stamp))

    def call(self, client, request):
        future = client.call_async(request)
        self.probe.wait_until(future.done, 30, f'{client.srv_name} answered')
        return future.result()

    def state(self) -> str:
        return self.call(self.get_state, GetState.Request()).current_state.label

    def transition(self, transition_id: int) -> bool:
        request = ChangeState.Request(transition=Transition(id=transition_id))
        return self.call(self.change_state, request).success

    def engage(self, on: bool) -> SetBool.Response:
        return self.call(self.engage_client, SetBool.Request(data=on))

    def set_double(self, name: str, value: float) -> bool:
        request = SetParameters.Request(parameters=[Parameter(name=name, value=ParameterValue(
            type=ParameterType.PARAMETER_DOUBLE, double_value=value))])
        return self.call(self.set_parameters, request).results[0].successful

    def close(self) -> int:
        self.probe.close()
        return self.ctl.sigint()


@pytest.fixture
def managed(request):
    made = []

    def make(domain_id, **params):
        made.append(Managed(domain_id, params))
        return made[-1]
    yield make
    for m in made:
        m.close()


def _commands_answer_imu_after_activate(m: Managed, enable) -> None:
    """Enable (activate or engage), then every imu after it is answered, at 5 Hz."""
    n_sent = len(m.sent)
    assert enable()
    first_after = len(m.sent)  # the imu sent while the transition ran may be answered
    m.probe.wait_until(lambda: len(m.elevons) >= 1, 5, 'a command after activate')
    # Within one sample: the first command answers the imu that followed activate at
    # the latest (or the one sent during the transition).
    assert m.elevons[0][0] in m.sent[max(n_sent, first_after - 1):first_after + 1]
    m.probe.spin_for(3.0)
    answered = {stamp for stamp, _, _ in m.elevons}
    after = m.sent[first_after + 1:-1]
    assert len(after) >= 10 and all(s in answered for s in after)  # one per imu: 5 Hz
    assert abs(m.dD[-1]) > 0.1  # the law commands (roll 5 deg, reference 0)


def _deactivate_ramps_to_neutral_then_stops(m: Managed, disable) -> None:
    m.dD.clear()
    m.elevons.clear()
    assert disable()
    m.probe.spin_for(RAMP_S + 2.0)
    n = ramp_samples(RAMP_S, TAU)
    assert 1 <= len(m.dD) <= n + 1  # the ramp (one law command may cross the transition)
    assert m.dD[-1] == 0.0  # neutral
    ramp = [abs(v) for v in m.dD]
    assert all(b <= a + 1e-9 for a, b in zip(ramp, ramp[1:]))  # towards neutral
    count = len(m.dD)
    m.probe.spin_for(2.0)
    assert len(m.dD) == count and len(m.elevons) == count  # then nothing


def test_lifecycle_services_sequence_the_controller(managed):
    m = managed(120)
    assert m.state() == 'unconfigured'
    m.imu_on = True
    assert m.transition(Transition.TRANSITION_CONFIGURE)
    assert m.state() == 'inactive'
    m.probe.spin_for(5.0)
    assert len(m.sent) >= 20
    assert m.elevons == [] and m.dD == []  # inactive: no command at all
    assert m.diagnostics[-1]['lifecycle_state'] == 'inactive'
    _commands_answer_imu_after_activate(
        m, lambda: m.transition(Transition.TRANSITION_ACTIVATE))
    assert m.state() == 'active'
    _deactivate_ramps_to_neutral_then_stops(
        m, lambda: m.transition(Transition.TRANSITION_DEACTIVATE))
    assert m.state() == 'inactive'
    assert m.transition(Transition.TRANSITION_CLEANUP)
    assert m.state() == 'unconfigured'
    assert m.transition(Transition.TRANSITION_UNCONFIGURED_SHUTDOWN)
    m.probe.close()
    assert m.ctl.wait(10) == 0  # finalized: the process ends by itself, status 0


def test_a_refused_design_fails_configure_and_the_node_stays_up(managed):
    m = managed(121, q_per_s=5.0)  # the table allows it, Gao's law does not (q*tau = 1)
    assert not m.transition(Transition.TRANSITION_CONFIGURE)
    assert m.state() == 'unconfigured'
    m.probe.wait_until(lambda: any('1 - q*tau > 0' in d['message'] for d in m.diagnostics),
                       5, 'the reason on /diagnostics')
    assert m.diagnostics[-1]['lifecycle_state'] == 'unconfigured'
    refused = m.engage(True)
    assert not refused.success and 'not configured' in refused.message
    assert '1 - q*tau > 0' in refused.message
    assert m.set_double('q_per_s', 0.4)  # unconfigured: parameters may be fixed, then
    assert m.transition(Transition.TRANSITION_CONFIGURE)
    assert m.state() == 'inactive'
    assert m.ctl.alive()


def test_engage_service_activates_and_deactivates_and_refuses_with_reasons(managed):
    m = managed(122)
    m.probe.spin_for(1.0)
    refused = m.engage(True)
    assert not refused.success and 'refused: not configured' in refused.message
    assert m.transition(Transition.TRANSITION_CONFIGURE)
    refused = m.engage(True)  # no imu yet: the failsafe would hold
    assert not refused.success
    assert refused.message == 'refused: failsafe: no state received yet'
    assert m.state() == 'inactive'
    m.imu_on = True
    m.probe.wait_until(lambda: len(m.sent) >= 3, 5, 'imu flowing')
    _commands_answer_imu_after_activate(m, lambda: m.engage(True).success)
    assert m.state() == 'active'
    assert m.engage(True).message == 'already engaged (active)'
    _deactivate_ramps_to_neutral_then_stops(m, lambda: m.engage(False).success)
    assert m.state() == 'inactive'
    m.imu_on = False  # imu stops: the state goes stale, engaging is refused
    m.probe.spin_for(1.0)
    refused = m.engage(True)
    assert not refused.success and 'refused: failsafe: state is' in refused.message
    assert 'state_timeout_s' in refused.message
    assert m.state() == 'inactive'

"""The declarations through a live controller node: ranges, shipped files, a new law.

The controller runs in this process (so that a law registered by the test is in its
registry), on its own domain; a probe node calls its parameter services as ``ros2 param``
does. Domain 91 (this helper's).
"""

import math
import os
from pathlib import Path
import sys

import pytest

pytestmark = pytest.mark.ros
rclpy = pytest.importorskip('rclpy', reason='rclpy (ros-rclpy) not installed')

from p15035_autopilot.control.autopilot import (  # noqa: E402, I100
    AutopilotConfig, LateralAutopilot, LAWS, parameter_declarations, SHARED)
from p15035_autopilot.model.declare import declarations  # noqa: E402
from p15035_autopilot.params import tables as P  # noqa: E402
from p15035_autopilot.params.reader import load_parameters  # noqa: E402
from p15035_autopilot.runners.processes import ros_environment  # noqa: E402
from rcl_interfaces.srv import (  # noqa: E402
    DescribeParameters, SetParameters, SetParametersAtomically)
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.node import Node  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
import yaml  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
DOMAIN = 91
CONTROLLER_FILES = [ROOT / 'config' / 'controller.yaml', ROOT / 'config' / 'closed_loop.yaml',
                    *sorted((ROOT / 'config' / 'tuned' / 'robust').glob('*.yaml'))]
NODE_CLASSES = {'controller': ('p15035_autopilot.nodes.controller', 'Controller'),
                'plant_sim': ('p15035_autopilot.nodes.plant_sim', 'PlantSim'),
                'reference': ('p15035_autopilot.nodes.reference', 'ReferenceNode'),
                'recorder': ('p15035_autopilot.nodes.recorder', 'Recorder'),
                'live_view': ('p15035_autopilot.nodes.live_view', 'LiveView'),
                'mavlink_bridge': ('p15035_autopilot.nodes.mavlink_bridge', 'MavlinkBridge'),
                'jsbsim_sim': ('p15035_autopilot.nodes.jsbsim_sim', 'JSBSimSim')}
"""The nodes whose shipped files are loaded live here (in this process)."""
COMPANIONS = {'release_band_deg': {'capture_band_deg': 0.0001}}
"""Values set with a probe so that only its own range decides (release > capture)."""


class Live:
    """A controller node and a probe node on one executor, with the parameter clients."""

    def __init__(self, *ros_args: str, node: str = 'controller'):
        import importlib
        rclpy.init(args=['--ros-args', *(('-p', 'autostart:=true') if node == 'controller'
                                         else ()), *ros_args])
        module, cls = NODE_CLASSES[node]
        try:
            self.controller = getattr(importlib.import_module(module), cls)()
        except BaseException:
            rclpy.shutdown()
            raise
        self.probe = Node('declared_parameters_probe')
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(self.controller)
        self.executor.add_node(self.probe)
        self.atomic = self.probe.create_client(
            SetParametersAtomically, f'/{node}/set_parameters_atomically')
        self.single = self.probe.create_client(SetParameters, f'/{node}/set_parameters')
        self.describe = self.probe.create_client(DescribeParameters,
                                                 f'/{node}/describe_parameters')
        for client in (self.atomic, self.single, self.describe):
            self._spin_until(client.service_is_ready, 10.0, client.srv_name)

    def _spin_until(self, done, timeout_s: float, what: str):
        import time
        end = time.monotonic() + timeout_s
        while not done():
            if time.monotonic() > end:
                raise AssertionError(f'timed out waiting for {what}')
            self.executor.spin_once(timeout_sec=0.02)

    def call(self, client, request):
        future = client.call_async(request)
        self._spin_until(future.done, 10.0, client.srv_name)
        return future.result()

    def set_atomically(self, **values) -> tuple[bool, str]:
        """Set ``values`` at once; "busy" or "designing" (the change budget) is sent again."""
        msgs = [Parameter(k, value=v).to_parameter_msg() for k, v in values.items()]
        for _ in range(20):
            result = self.call(self.atomic,
                               SetParametersAtomically.Request(parameters=msgs)).result
            if not result.reason.startswith(('busy:', 'designing:')):
                break
            self._spin_for(0.3)
        return result.successful, result.reason

    def set_one(self, msg):
        """Set one parameter message (what ros2 param load sends), again if busy/designing."""
        for _ in range(20):
            result = self.call(self.single, SetParameters.Request(parameters=[msg])).results[0]
            if not result.reason.startswith(('busy:', 'designing:')):
                break
            self._spin_for(0.3)
        return result

    def _spin_for(self, seconds: float):
        import time
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=0.02)

    def close(self):
        if self.executor is None:
            return
        self.executor.shutdown()
        self.executor = None
        self.probe.destroy_node()
        self.controller.destroy_node()
        rclpy.try_shutdown()


@pytest.fixture
def live_env(monkeypatch):
    for key, value in ros_environment(DOMAIN).items():
        if key.startswith(('ROS_', 'RMW_')):
            monkeypatch.setenv(key, value)
    lives = []

    def start(*ros_args):
        lives.append(Live(*ros_args))
        return lives[-1]
    yield start
    for live in lives:
        live.close()


def _law_for(name: str) -> str:
    """Return a law that declares ``name`` (it flies while the parameter is probed)."""
    for law, cls in LAWS.items():
        if name in {d.name for d in declarations(cls.Params)}:
            return law
    return SHARED['law'].default


def _probes():
    """(name, law, value, the value's probed entry): just inside, on, just outside each end."""
    for name, d in parameter_declarations().items():
        if name in SHARED or d.kind not in ('float', 'float[]'):
            continue
        for end in (d.low, d.high):
            if end is None:
                continue
            delta = 1e-3 * max(1.0, abs(end))
            for v in (end - delta, end, end + delta):
                value = v if d.kind == 'float' else [v, *d.default[1:]]
                yield name, _law_for(name), value, v


def test_every_range_end_is_judged_alike_by_the_node_and_the_core(live_env):
    live = live_env()
    defaults = {name: live.controller.get_parameter(name).value
                for name in parameter_declarations()}
    checked = 0
    for name, law, value, entry in _probes():
        extra = COMPANIONS.get(name, {})
        try:
            LateralAutopilot(AutopilotConfig.of(law=law, **extra, **{name: value}))
            core = True
        except ValueError:
            core = False
        # The declared range is the law's own condition: the core says what it says.
        assert core == parameter_declarations()[name].accepts(entry), (name, value)
        node, reason = live.set_atomically(law=law, **extra, **{name: value})
        assert node == core, (name, law, value, reason)
        if not node:
            assert reason, (name, value)
        else:       # back to the defaults for the next probe
            restore = {k: defaults[k] for k in ('law', name, *extra)}
            assert live.set_atomically(**restore)[0], restore
        checked += 1
    assert checked >= 90      # 34 range ends x 3 values today


def test_shipped_controller_files_load_through_params_file_and_set_parameters(live_env):
    from rclpy.parameter import parameter_dict_from_yaml_file
    read_only = {n for n, p in P.CONTROLLER.items() if p.read_only}
    for path in CONTROLLER_FILES:
        expected = load_parameters(path, 'controller')
        expected.pop('use_sim_time', None)
        live = live_env('--params-file', str(path))
        for name, value in expected.items():     # --params-file: rcl read every value
            got = live.controller.get_parameter(name).value
            got = list(got) if isinstance(value, list) else got
            assert got == value and type(got) is type(value), (path.name, name, got)
        # SetParameters with the values as typed: every one accepted.
        for name, value in expected.items():
            if name in read_only:
                continue                               # set at start-up only
            result = live.set_one(Parameter(name, value=value).to_parameter_msg())
            assert result.successful, (path.name, name, value, result.reason)
        # What ros2 param load sends (rclpy reads str(value) back as YAML): a float that
        # Python prints with an exponent and no point (1e-06) arrives as a string, which
        # the nodes read back as the double (nodes.params.numbers_from_text).
        if path.name != 'closed_loop.yaml':              # /**/node keys: rcl only
            msgs = parameter_dict_from_yaml_file(str(path), True, ['/controller'])
            for name, msg in msgs.items():
                if name in read_only or name == 'use_sim_time':
                    continue
                result = live.set_one(msg)
                assert result.successful, (path.name, name, expected[name], result.reason)
                got = live.controller.get_parameter(name).value
                got = list(got) if isinstance(expected[name], list) else got
                assert got == expected[name], (path.name, name, got)
        live.close()


def test_a_new_law_is_described_and_flown_by_the_node(live_env, monkeypatch):
    sys.path.insert(0, str(Path(__file__).parent))
    try:
        from test_new_law import SuperTwistingRoll
    finally:
        sys.path.pop(0)
    monkeypatch.setitem(LAWS, 'st', SuperTwistingRoll)
    live = live_env()
    response = live.call(live.describe, DescribeParameters.Request(
        names=['k1_per_s', 'k2_per_s2', 'law']))
    k1, k2, law = response.descriptors
    assert (k1.floating_point_range[0].from_value,
            k1.floating_point_range[0].to_value) == (0.0, sys.float_info.max)
    assert (k2.floating_point_range[0].from_value, k2.floating_point_range[0].to_value) == (
        0.0, 5.0)
    assert k1.additional_constraints == '0 < k1_per_s' and '[1/s]' in k1.description
    assert k2.additional_constraints == '0 <= k2_per_s2 < 5'
    assert 'st' in law.additional_constraints
    assert live.set_atomically(k1_per_s=0.0)[0] is False          # the open end
    assert live.set_atomically(k2_per_s2=5.0)[0] is False
    assert live.set_atomically(law='st', k1_per_s=2.0)[0] is True
    assert live.controller.autopilot.config.gains.k1_per_s == 2.0
    assert math.isfinite(live.controller.autopilot.step([3.0, 0.0]).command.dD_deg)
    assert os.environ['ROS_DOMAIN_ID'] == str(DOMAIN)


@pytest.mark.parametrize('node', sorted(set(NODE_CLASSES) - {'controller'}))
def test_shipped_node_files_load_through_params_file_and_set_parameters(
        node, tmp_path, monkeypatch):
    given = {}                                    # set on the command line, not from the file
    if node == 'mavlink_bridge':                  # signing is required: a key of its own
        key = tmp_path / 'key'
        key.write_bytes(os.urandom(32))
        key.chmod(0o600)
        given['signing_key_file'] = str(key)
    extra = [a for k, v in given.items() for a in ('-p', f'{k}:={v}')]
    from p15035_autopilot.params.tables import table
    from rclpy.parameter import parameter_dict_from_yaml_file
    read_only = {n for n, p in table(node).items() if p.read_only}
    scenario = ROOT / 'config' / 'closed_loop.yaml'
    for path in (ROOT / 'config' / f'{node}.yaml', scenario):
        if path == scenario and f'/**/{node}' not in yaml.safe_load(path.read_text()):
            continue
        expected = load_parameters(path, node)
        expected.pop('use_sim_time', None)
        for k in given:
            expected.pop(k, None)
        (tmp_path / path.stem).mkdir()
        monkeypatch.chdir(tmp_path / path.stem)  # a recorder's bag per file
        live = Live('--params-file', str(path), *extra, node=node)
        try:
            for name, value in expected.items():
                got = live.controller.get_parameter(name).value
                got = list(got) if isinstance(value, list) else got
                assert got == value, (path.name, name, got)
                if name not in read_only:
                    result = live.set_one(Parameter(name, value=value).to_parameter_msg())
                    assert result.successful, (path.name, name, value, result.reason)
            if path.name != 'closed_loop.yaml':          # /**/node keys: rcl only
                msgs = parameter_dict_from_yaml_file(str(path), True, [f'/{node}'])
                for name, msg in msgs.items():
                    if name in read_only or name == 'use_sim_time' or name in given:
                        continue
                    result = live.set_one(msg)
                    assert result.successful, (path.name, name, result.reason)
        finally:
            live.close()

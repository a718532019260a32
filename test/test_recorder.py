"""The recorder node's bags, read back by an independent reader (rosbags), and the live view.

Domains 61-66, one per test.
"""

import json
import math
from pathlib import Path
import socket
import struct
import threading

import pytest

rclpy = pytest.importorskip('rclpy', reason='rclpy (ros-rclpy) not installed')
rosbag2_reader = pytest.importorskip('rosbags.rosbag2', reason='rosbags not installed')
typesys = pytest.importorskip('rosbags.typesys', reason='rosbags not installed')

from mcap.reader import make_reader  # noqa: E402, I100
from msg_adapters import ros as adapters  # noqa: E402
from p15035_autopilot.runners.processes import Children, executable, ros_environment  # noqa
from p15035_autopilot.runners.processes import wait_for  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from sensor_msgs.msg import Imu, JointState  # noqa: E402
from support.ros import NodeProcess, Probe  # noqa: E402

# ros: starts rclpy nodes or DDS participants; slow: takes more than about 20 s
pytestmark = [pytest.mark.ros, pytest.mark.slow]

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / 'config' / 'closed_loop.yaml'
TAU_NS = 200_000_000
LOOP_TOPICS = ('/clock', '/imu', '/roll_reference', '/elevons', '/elevon_difference',
               '/sliding_surface', '/reference_model_roll', '/diagnostics')


def _typestore(connections):
    """Return a rosbags type store of the bag's own message definitions (nothing built in)."""
    store = typesys.get_typestore(typesys.Stores.EMPTY)
    for c in connections:
        store.register(typesys.get_types_from_msg(c.msgdef.data, c.msgtype))
    return store


def _lockstep_run(tmp_path, domain_id, steps, extra=()):
    """Run recorder, reference, controller and plant_sim (exit_when_done) for ``steps``."""
    env = ros_environment(domain_id)
    bag = tmp_path / 'bag'
    procs = Children()
    base = ['--ros-args', '--params-file', str(SCENARIO)]
    try:
        procs.start('recorder', [executable('recorder'), *base, '-p', f'path:={bag}'],
                    tmp_path, env=env)
        for name in ('reference', 'controller', *extra):
            procs.start(name, [executable(name), *base], tmp_path, env=env)
        procs.start('plant_sim', [executable('plant_sim'), *base, '-p', f'max_steps:={steps}',
                                  '-p', 'min_imu_subscribers:=2', '-p', 'exit_when_done:=true'],
                    tmp_path, env=env)
        assert wait_for(lambda: not procs['plant_sim'].alive(), 120.0), procs.failure()
        plant_code = procs['plant_sim'].returncode
    finally:
        codes = procs.stop()
    return bag, plant_code, codes, procs


def test_recorder_bag_opens_in_rosbags_with_qos_sim_time_span_and_stamps(tmp_path):
    """rosbag2 layout, offered QoS per topic, span = steps * tau, 0 failed deserialisations."""
    steps = 100
    bag, plant_code, codes, procs = _lockstep_run(tmp_path, 61, steps)
    assert plant_code == 0, procs['plant_sim'].output()
    assert codes == {'recorder': 0, 'reference': 0, 'controller': 0, 'plant_sim': 0}, codes
    assert sorted(p.name for p in bag.iterdir()) == ['bag_0.mcap', 'metadata.yaml']

    with rosbag2_reader.Reader(bag) as reader:
        topics = {c.topic: c for c in reader.connections}
        for topic in LOOP_TOPICS:
            assert topic in topics, sorted(topics)
        for c in reader.connections:
            assert c.ext.serialization_format == 'cdr'
            assert c.ext.offered_qos_profiles, f'no offered QoS for {c.topic}'
        assert topics['/imu'].ext.offered_qos_profiles[0].reliability.name == 'RELIABLE'
        assert topics['/imu'].msgcount == topics['/elevons'].msgcount == steps
        # Log time is sim time: 0 (start-up ticks) .. steps * tau (plant_sim's last /clock).
        assert reader.start_time == 0
        assert abs(reader.duration - steps * TAU_NS) <= 1  # rosbags: end is exclusive (+1 ns)
        store = _typestore(reader.connections)
        failures, imu_publish, elevon_stamps = 0, [], []
        for c, log_time, raw in reader.messages():
            try:
                msg = store.deserialize_cdr(raw, c.msgtype)
            except Exception:  # noqa: B902 - count every failure
                failures += 1
                continue
            if c.topic == '/imu':
                imu_publish.append(msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec)
                assert log_time >= imu_publish[-1]  # logged once its sample time had come
            elif c.topic == '/elevons':
                elevon_stamps.append(msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec)
        assert failures == 0
        assert imu_publish == [k * TAU_NS for k in range(steps)]
        assert elevon_stamps == imu_publish  # each command carries the stamp of its state

    # The MCAP file itself: ros2 profile, ros2msg schemas only for recorded types, publish
    # time = header stamp, rosbag2 metadata record.
    with (bag / 'bag_0.mcap').open('rb') as f:
        reader = make_reader(f)
        header = reader.get_header()
        summary = reader.get_summary()
        assert header.profile == 'ros2'
        used = {c.schema_id for c in summary.channels.values()}
        assert set(summary.schemas) == used
        assert all(s.encoding == 'ros2msg' for s in summary.schemas.values())
        assert all(c.message_encoding == 'cdr' and 'offered_qos_profiles' in c.metadata
                   for c in summary.channels.values())
        imu_id = next(i for i, c in summary.channels.items() if c.topic == '/imu')
        publish = [m.publish_time for _, c, m in reader.iter_messages(topics=['/imu'])
                   if c.id == imu_id]
        assert publish == [k * TAU_NS for k in range(steps)]
        assert any(m.name == 'rosbag2' for m in reader.iter_metadata())


def test_recorder_refuses_an_existing_bag_with_one_line(tmp_path):
    (tmp_path / 'bag').mkdir()
    rec = NodeProcess('recorder', 62, {'path': str(tmp_path / 'bag')})
    code = rec.proc.wait(timeout=30)
    lines = [line for line in rec.output().splitlines() if line.strip()]
    assert code == 1 and len(lines) == 1 and 'already exists' in lines[0], lines


def test_start_up_errors_are_one_line_and_exit_1():
    """Out-of-range, wrong-type and refused values, and a bad params file: one line, exit 1."""
    cases = (({'eps': -1.0}, 'eps'), ({'eps': 'abc'}, 'eps'), ({'law': 'foo'}, 'law'),
             ({'reference_timeout_s': -2.0}, 'reference_timeout_s'))
    for params, name in cases:
        ctl = NodeProcess('controller', 63, params)
        code = ctl.proc.wait(timeout=30)
        lines = [line for line in ctl.output().splitlines() if line.strip()]
        assert code == 1 and len(lines) == 1, (params, lines)
        assert lines[0].startswith('controller: ') and name in lines[0], lines
        assert 'Traceback' not in ctl.output()
    bad = NodeProcess('plant_sim', 63, params_file=Path('/nonexistent/params.yaml'))
    assert bad.proc.wait(timeout=30) == 1
    assert 'Traceback' not in bad.output() and 'params file' in bad.output()


def _free_port():
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


class FoxgloveClient:
    """A minimal Foxglove WebSocket protocol client (websockets) that decodes with rosbags."""

    def __init__(self, port):
        from websockets.sync.client import connect
        self.ws = connect(f'ws://127.0.0.1:{port}',
                          subprotocols=['foxglove.sdk.v1', 'foxglove.websocket.v1'],
                          open_timeout=60)
        self.channels, self.subscribed, self.messages = {}, {}, {}
        self.advertised = threading.Event()  # set once the advertised channels are subscribed
        self.store = typesys.get_typestore(typesys.Stores.EMPTY)
        self.stop = False
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self):
        from websockets.exceptions import ConnectionClosed
        next_id = 1
        try:
            while not self.stop:
                try:
                    frame = self.ws.recv(timeout=0.2)
                except TimeoutError:
                    continue
                if isinstance(frame, str):
                    op = json.loads(frame)
                    if op.get('op') == 'advertise':
                        subs = []
                        for ch in op['channels']:
                            self.channels[ch['id']] = ch
                            self.store.register(typesys.get_types_from_msg(
                                ch['schema'], ch['schemaName']))
                            self.subscribed[next_id] = ch
                            subs.append({'id': next_id, 'channelId': ch['id']})
                            next_id += 1
                        self.ws.send(json.dumps({'op': 'subscribe', 'subscriptions': subs}))
                        if {'/imu', '/elevons'} <= {c['topic'] for c in self.channels.values()}:
                            self.advertised.set()
                elif frame and frame[0] == 0x01:  # message data
                    sub_id, _log_time = struct.unpack_from('<IQ', frame, 1)
                    ch = self.subscribed[sub_id]
                    msg = self.store.deserialize_cdr(bytes(frame[13:]), ch['schemaName'])
                    self.messages.setdefault(ch['topic'], []).append(msg)
        except ConnectionClosed:
            pass

    def close(self):
        self.stop = True
        self.thread.join(timeout=5)
        self.ws.close()


def test_live_view_streams_decodable_roll_and_elevons(cleanup_probe):
    """A WebSocket client subscribes and decodes imu (roll) and elevons from the live view."""
    pytest.importorskip('foxglove', reason='foxglove-sdk not installed')
    pytest.importorskip('websockets', reason='websockets not installed')
    probe = cleanup_probe(Probe(64))
    port = _free_port()
    view = cleanup_probe(NodeProcess('live_view', 64, {'port': port}))
    reliable = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
    imu_pub = probe.node.create_publisher(Imu, 'imu', reliable)
    elevons_pub = probe.node.create_publisher(JointState, 'elevons', reliable)
    assert wait_for(lambda: _port_open(port), 60.0), view.output()
    client = cleanup_probe(FoxgloveClient(port))
    assert client.advertised.wait(60.0), client.channels
    roll_deg, left_deg = 7.5, 3.0

    def publish():
        now = probe.node.get_clock().now().nanoseconds
        imu_pub.publish(adapters.attitude_to_imu(roll_deg, 20.0, now))
        elevons_pub.publish(adapters.elevons_to_joint_state(left_deg, -left_deg, now))

    probe.node.create_timer(0.05, publish)
    probe.wait_until(lambda: len(client.messages.get('/imu', [])) >= 5
                     and len(client.messages.get('/elevons', [])) >= 5, 120,
                     'decoded imu and elevons on the WebSocket')
    imu = client.messages['/imu'][-1]
    q = imu.orientation
    roll = math.degrees(math.atan2(2 * (q.w * q.x + q.y * q.z), 1 - 2 * (q.x ** 2 + q.y ** 2)))
    assert roll == pytest.approx(roll_deg, abs=1e-9)
    elevons = client.messages['/elevons'][-1]
    assert list(elevons.name) == ['left_elevon', 'right_elevon']
    assert math.degrees(elevons.position[0]) == pytest.approx(left_deg, abs=1e-9)
    schemas = {ch['topic']: (ch['encoding'], ch['schemaEncoding'])
               for ch in client.channels.values()}
    assert schemas['/imu'] == ('cdr', 'ros2msg')
    client.close()
    assert view.sigint() == 0


def _port_open(port):
    with socket.socket() as s:
        s.settimeout(0.2)
        return s.connect_ex(('127.0.0.1', port)) == 0


@pytest.fixture
def cleanup_probe():
    """Close probes, clients and stop processes registered through the returned function."""
    items = []

    def add(item):
        items.append(item)
        return item
    yield add
    for item in reversed(items):
        if isinstance(item, NodeProcess):
            item.sigint()
        else:
            item.close()


def test_shipped_foxglove_layout_plots_the_recorded_topics():
    """The layout's plot paths name topics and fields that a recording holds."""
    layout = json.loads((ROOT / 'config' / 'foxglove_layout.json').read_text())
    text = json.dumps(layout)
    import importlib.util
    spec = importlib.util.spec_from_file_location('foxglove_layout',
                                                  ROOT / 'tools' / 'foxglove_layout.py')
    if importlib.util.find_spec('foxglove') is not None:
        tool = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(tool)
        assert tool.main(['--check']) == 0, 'run .venv/bin/python tools/foxglove_layout.py'
    for path in ('/imu.orientation.@rpy.roll.@degrees', '/roll_reference.data.@degrees',
                 '/elevons.position[0].@degrees', '/sliding_surface.vector.x'):
        assert path in text, path


def test_main_job_live_view_streams_roll_and_elevons_to_a_websocket_client(tmp_path):
    """``closed_loop --foxglove --foxglove-wait``: a connected client decodes imu and elevons.

    Event driven, no sleeps: the client subscribes on the server's advertise; step 0
    waits until the live view reports that subscription (its subscribe events), so the
    client is there for the whole run whatever the load; generous timeouts.
    """
    pytest.importorskip('foxglove', reason='foxglove-sdk not installed')
    pytest.importorskip('websockets', reason='websockets not installed')
    from p15035_autopilot.runners import closed_loop
    port = _free_port()
    steps = 300
    result = {}
    runner = threading.Thread(target=lambda: result.update(m=closed_loop.run(
        tmp_path, steps=steps, domain_id=65, timeout_s=240.0, foxglove_port=port,
        foxglove_wait=True)), daemon=True)
    runner.start()
    client = None
    try:
        assert wait_for(lambda: _port_open(port) or not runner.is_alive(), 120.0)
        assert runner.is_alive(), result
        client = FoxgloveClient(port)
        assert client.advertised.wait(60.0), client.channels
        runner.join(timeout=300)
        assert not runner.is_alive(), 'the main job did not end'
    finally:
        if client is not None:
            client.close()
    m = result['m']
    assert m['failed'] == [] and m['exit_codes']['live_view'] == 0, m
    imu, elevons = client.messages.get('/imu', []), client.messages.get('/elevons', [])
    assert len(imu) >= 10 and len(elevons) >= 10, {k: len(v) for k, v in client.messages.items()}
    # Decoded values within the run's bounds: |roll| <= 10 deg reference + overshoot, limits.
    assert all(abs(e.position[0]) <= math.radians(25.0) for e in elevons)
    assert all(-0.2 <= q.orientation.x <= 0.2 for q in imu)
    # Subscribed before step 0: the client saw the first samples (stamp 0) of the run.
    assert min(q.header.stamp.sec * 10**9 + q.header.stamp.nanosec for q in imu) == 0

"""A recorder killed with SIGKILL mid-run leaves a bag that can be read (issue 18.4).

The probe publishes one numbered std_msgs/Float64 per 20 ms; the recorder node records
it, at log level debug, so that its log says ``received /numbers #N`` for each message
before it writes it (the count it had received, on stderr, which is unbuffered); SIGKILL
while the numbers still flow, once 200 are recorded. Then ``p15035 bag-recover`` and
rosbags' rosbag2 Reader: every message the recorder had received, in order, none
invented (the one being written at the kill may be cut short: at most one fewer).
Domain 98.
"""

from __future__ import annotations

from pathlib import Path
import signal
import subprocess
import sys

import pytest

pytestmark = pytest.mark.ros
pytest.importorskip('rclpy', reason='rclpy (ros-rclpy) not installed')
pytest.importorskip('rosbags', reason='rosbags (the independent reader) not installed')

from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402, I100
from msg_adapters import ros as adapters  # noqa: E402
from p15035_autopilot.runners.processes import Child, executable, ros_arguments  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from std_msgs.msg import Float64  # noqa: E402
from support.ros import Probe, ros_env  # noqa: E402

RELIABLE = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
PERIOD_S = 0.02


def test_a_killed_recorder_leaves_a_recoverable_bag(tmp_path):
    from rosbags.highlevel import AnyReader
    probe = Probe(98)
    bag = tmp_path / 'bag'
    log = tmp_path / 'recorder.log'
    rec = Child([executable('recorder'), *ros_arguments(
        {'path': str(bag), 'diagnostics_period_s': 0.1}), '--log-level', 'recorder:=debug'],
        name='recorder', log=log, env=ros_env(98))
    try:
        pub = probe.node.create_publisher(Float64, '/numbers', RELIABLE)
        counts = {'recorded': 0}

        def on_diag(msg):
            values = adapters.diagnostic_values(msg)
            if 'messages /numbers' in values:
                counts['recorded'] = int(values['messages /numbers'])
        probe.node.create_subscription(DiagnosticArray, '/diagnostics', on_diag, RELIABLE)
        probe.wait_until(lambda: pub.get_subscription_count() > 0, 30, 'recorder subscribed')
        sent = 0

        def send():
            nonlocal sent
            pub.publish(Float64(data=float(sent)))
            sent += 1
        probe.node.create_timer(PERIOD_S, send)
        probe.wait_until(lambda: counts['recorded'] >= 200, 60, '200 recorded')
        rec.signal(signal.SIGKILL)  # the timer keeps publishing: mid-stream
        assert rec.wait(10) == -9
        sent_at_kill = sent
    finally:
        rec.stop()
        probe.close()
    received = [int(line.rsplit('#', 1)[1]) for line in log.read_text().splitlines()
                if 'received /numbers #' in line]
    assert received == list(range(1, len(received) + 1)) and len(received) >= 200
    assert (bag / 'metadata.yaml').is_file()  # written at start, updated at checkpoints
    out = subprocess.run([str(Path(sys.executable).parent / 'p15035'), 'bag-recover',
                          str(bag), '--json'], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    with AnyReader([bag]) as reader:
        numbers = [c for c in reader.connections if c.topic == '/numbers']
        values = [reader.deserialize(raw, c.msgtype).data
                  for c, _, raw in reader.messages(connections=numbers)]
    assert values == [float(k) for k in range(len(values))]  # in order, none invented
    # Every message received is on disk, but the one being written at the kill.
    assert len(received) - 1 <= len(values) <= len(received), (len(values), len(received))
    print(f'\nrecorder killed after receiving {len(received)} (published {sent_at_kill}): '
          f'{len(values)} in the recovered bag')
    assert (bag / f'{bag.name}_0.mcap.orig').is_file()
    # A second recovery finds a finished bag and leaves it.
    again = subprocess.run([str(Path(sys.executable).parent / 'p15035'), 'bag-recover',
                            str(bag)], capture_output=True, text=True, timeout=60)
    assert again.returncode == 0 and 'is complete' in again.stdout

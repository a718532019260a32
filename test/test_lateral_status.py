"""p15035_msgs/LateralStatus on /lateral_status: one per step, stamped with its imu.

Skipped where the interfaces are not built (``make interfaces``, run by ``make setup``;
needs cmake and a compiler): the controller then publishes no status and runs on the
stamped standard types alone.
"""

import math

from geometry_msgs.msg import Vector3Stamped
from msg_adapters import ros as adapters
from msg_adapters import status
from p15035_autopilot.nodes.qos import LOOP_WRITER
from p15035_autopilot.runners.recording import read_topics
import pytest
from sensor_msgs.msg import Imu
from support.ros import NodeProcess, Probe

pytestmark = [pytest.mark.ros,
              pytest.mark.skipif(status.LateralStatus is None, reason=status.MISSING)]


def test_lateral_status_answers_each_imu_with_the_step_values():
    probe = Probe(125)
    ctl = NodeProcess('controller', 125, {'trigger': 'imu', 'imu_qos': 'reliable',
                                          'law': 'dsmc'})
    got, dD = [], {}
    try:
        node = probe.node
        sub = node.create_subscription(status.LateralStatus, 'lateral_status', got.append,
                                       LOOP_WRITER)
        node.create_subscription(Vector3Stamped, 'elevon_difference', lambda m: dD.update(
            {adapters.stamp_to_ns(m.header.stamp): m.vector.x}), LOOP_WRITER)
        pub = node.create_publisher(Imu, 'imu', LOOP_WRITER)
        probe.wait_until(lambda: sub.get_publisher_count() >= 1 and pub.get_subscription_count()
                         >= 1, 60, 'the controller matched')
        sent = []
        for roll in (4.0, 3.0, 2.0, 1.0, 0.5, 0.0, -0.5, -1.0):
            sent.append(node.get_clock().now().nanoseconds)
            pub.publish(adapters.attitude_to_imu(roll, 0.0, sent[-1]))
            probe.spin_for(0.2)
        probe.wait_until(lambda: sum(not m.failsafe_reason for m in got) >= len(sent)
                         and all(s in dD for s in sent), 10,
                         'a status per imu')
    finally:
        probe.close()
        assert ctl.sigint() == 0
    # On a loaded machine an imu can arrive later than state_timeout_s after the one before:
    # the controller then steps on its timer in failsafe (stamp = now, a reason given).
    failsafe = [m for m in got if m.failsafe_reason]
    assert all(m.mode != 'ok' and adapters.stamp_to_ns(m.header.stamp) not in sent
               for m in failsafe)
    got = [m for m in got if not m.failsafe_reason]
    stamps = [adapters.stamp_to_ns(m.header.stamp) for m in got]
    assert stamps == sent
    assert all(m.law == 'dsmc' and m.mode == 'ok' for m in got)
    assert [m.elevon_difference_rad for m in got] == [dD[s] for s in sent]
    assert got[0].roll_estimate_rad == pytest.approx(math.radians(4.0), abs=1e-9)
    assert all(m.roll_reference_rad == 0.0 and math.isfinite(m.sliding_variable)
               for m in got)
    assert any(abs(m.elevon_difference_rad) > 1e-3 for m in got)  # the law commands


def test_lockstep_main_job_records_lateral_status(tmp_path):
    from p15035_autopilot.runners import closed_loop

    m = closed_loop.run(tmp_path, steps=50, domain_id=126, timeout_s=90.0)
    assert m['failed'] == []
    imu, lateral = [], []
    for topic, _, msg in read_topics(m['mcap']):
        if topic == '/imu':
            imu.append(adapters.stamp_to_ns(msg.header.stamp))
        elif topic == '/lateral_status':
            lateral.append((adapters.stamp_to_ns(msg.header.stamp), msg.law, msg.mode))
    assert [s for s, _, _ in lateral][:50] == imu[:50]
    assert {(law, mode) for _, law, mode in lateral} == {('mrsmc', 'ok')}

"""px4_msgs: the NED/FRD <-> ENU/FLU adapter, and the controller flying a PX4 stand-in.

The adapter is checked against MAVLink's (msg_adapters.mavlink, scipy's rotations) and
by signs a reader can verify; the graph test runs controller + px4_bridge against
test/support/px4.py (PX4's offboard rules on the linear plant) in the test's own
domain: commands applied only once the offboard heartbeat has run, the roll held on the
reference, and PX4's failsafe 0.5 s after the heartbeat stops.
"""

import math
import os
import subprocess
import sys

from msg_adapters import px4
from msg_adapters import ros as adapters
from msg_adapters.mavlink import enu_flu_to_ned_frd as mavlink_enu_flu_to_ned_frd
from msg_adapters.mavlink import ned_frd_to_enu_flu as mavlink_ned_frd_to_enu_flu
import numpy as np
import pytest

pytestmark = [pytest.mark.ros,
              pytest.mark.skipif(px4.VehicleAttitude is None, reason=px4.MISSING or 'built')]

DOMAIN = 153
REFERENCE_DEG = 10.0
HEADING_DEG = 30.0
"""The stand-in flies NED heading 30 deg at psi = 0; the controller's yaw origin says so
(psi is a heading deviation the law's state carries: a wrong origin biases the roll)."""


def _roll_psi(q_ned_wxyz):
    """Model (roll, psi) [deg] the controller reads from the converted attitude."""
    w, x, y, z = px4.ned_frd_to_enu_flu(q_ned_wxyz)
    return adapters.quaternion_to_attitude([x, y, z, w])


@pytest.mark.parametrize('roll_deg', [-35.0, -5.0, 0.0, 12.5, 40.0])
@pytest.mark.parametrize('heading_deg', [0.0, 30.0, -120.0])
def test_a_known_ned_roll_and_heading_read_the_same_in_enu(roll_deg, heading_deg):
    q = px4.euler_to_ned_quaternion(math.radians(roll_deg), 0.0, math.radians(heading_deg))
    roll, psi = _roll_psi(q)
    assert roll == pytest.approx(roll_deg, abs=1e-9)  # right wing down stays positive
    assert adapters.wrap_180(psi - heading_deg) == pytest.approx(0.0, abs=1e-9)


def test_signs_of_the_frame_change():
    # Nose up in FRD is a negative FLU pitch (rotation about +y, the left wing).
    w, x, y, z = px4.ned_frd_to_enu_flu(px4.euler_to_ned_quaternion(0.0, math.radians(10), 0.0))
    yaw, pitch, roll = adapters._quaternion_to_euler_zyx(x, y, z, w)
    assert pitch == pytest.approx(math.radians(-10.0)) and abs(roll) < 1e-12
    # Flying north (NED yaw 0) is ENU yaw +90 deg; east (NED 90) is ENU 0.
    for ned_yaw, enu_yaw in ((0.0, 90.0), (90.0, 0.0), (180.0, -90.0)):
        w, x, y, z = px4.ned_frd_to_enu_flu(px4.euler_to_ned_quaternion(
            0.0, 0.0, math.radians(ned_yaw)))
        yaw = adapters._quaternion_to_euler_zyx(x, y, z, w)[0]
        assert adapters.wrap_180(math.degrees(yaw) - enu_yaw) == pytest.approx(0.0, abs=1e-9)


def test_the_conversion_is_mavlink_s_and_inverts(rng):
    for _ in range(200):
        roll, pitch, yaw = rng.uniform(-math.pi, math.pi), rng.uniform(-1.4, 1.4), \
            rng.uniform(-math.pi, math.pi)
        q = px4.euler_to_ned_quaternion(roll, pitch, yaw)
        w, x, y, z = px4.ned_frd_to_enu_flu(q)
        ref = mavlink_ned_frd_to_enu_flu(roll, pitch, yaw).as_quat()  # x, y, z, w
        assert abs(abs(np.dot(ref, [x, y, z, w])) - 1.0) < 1e-12  # the same rotation
        back = px4.enu_flu_to_ned_frd((w, x, y, z))
        assert abs(abs(np.dot(back, q)) - 1.0) < 1e-12
        from scipy.spatial.transform import Rotation
        euler = mavlink_enu_flu_to_ned_frd(Rotation.from_quat([x, y, z, w]))
        assert np.allclose(euler, (roll, pitch, yaw), atol=1e-9)


def test_servo_setpoints_normalise_clip_and_leave_the_rest_undriven():
    msg = px4.servo_setpoints(12.5, -30.0, 25.0, 123, left_servo=2, right_servo=5)
    control = list(msg.control)
    assert control[2] == pytest.approx(0.5) and control[5] == -1.0  # clipped at the limit
    assert all(math.isnan(v) for i, v in enumerate(control) if i not in (2, 5))
    assert msg.timestamp == msg.timestamp_sample == 123
    assert px4.servo_deflections(msg, 25.0, 2, 5) == pytest.approx((12.5, -25.0))
    with pytest.raises(ValueError):
        px4.servo_setpoints(math.nan, 0.0, 25.0, 0)
    beat = px4.offboard_heartbeat(7)
    assert beat.direct_actuator and not (beat.position or beat.velocity or beat.attitude
                                         or beat.body_rate or beat.thrust_and_torque)


def test_vehicle_attitude_becomes_the_imu_the_controller_reads():
    att = px4.attitude_to_vehicle_attitude(-20.0, 0.0, 45.0, 10**6)
    imu = px4.vehicle_attitude_to_imu(att, 5 * 10**9)
    roll, psi = adapters.imu_to_attitude(imu)
    assert roll == pytest.approx(-20.0, abs=1e-4) and psi == pytest.approx(45.0, abs=1e-4)
    assert adapters.stamp_to_ns(imu.header.stamp) == 5 * 10**9


@pytest.fixture
def graph(tmp_path):
    from rclpy.qos import QoSProfile
    from std_msgs.msg import Float64
    from support.px4 import Px4StandIn
    from support.ros import NodeProcess, Probe
    probe = Probe(DOMAIN, 'px4_standin')
    standin = Px4StandIn(probe.node, heading_deg=HEADING_DEG)
    ref_pub = probe.node.create_publisher(Float64, 'roll_reference', QoSProfile(depth=10))
    ref = adapters.deg_to_float64(REFERENCE_DEG)
    probe.node.create_timer(0.1, lambda: ref_pub.publish(ref))
    procs = [NodeProcess('px4_bridge', DOMAIN, log_dir=tmp_path),
             NodeProcess('controller', DOMAIN, {
                 'law': 'dsmc', 'trigger': 'imu', 'imu_qos': 'reliable',
                 'yaw_origin_rad': math.radians(90.0 - HEADING_DEG)},
                         log_dir=tmp_path)]
    try:
        yield probe, standin, procs
    finally:
        for p in procs:
            p.sigint()
        probe.close()


def test_controller_flies_the_px4_stand_in_through_the_bridge(graph):
    probe, standin, (bridge, controller) = graph
    probe.wait_until(lambda: any(s.offboard for s in standin.log), 60.0, 'offboard')
    engaged = next(i for i, s in enumerate(standin.log) if s.offboard)
    probe.spin_for(12.0)
    log = standin.log
    # Commands came before offboard, and none was applied then.
    assert log[engaged].servos_received > 0
    assert all(s.dD_deg == 0.0 for s in log[:engaged])
    # Offboard: PX4's rule, a heartbeat stream of ENGAGE_AFTER_S first.
    assert standin.stream_since is not None
    # The loop holds the reference roll (last 4 s of 12 s in offboard).
    held = [s.roll_deg for s in log[engaged:] if s.t_s > log[-1].t_s - 4.0]
    assert all(s.offboard for s in log[engaged:]), 'offboard lost while commanding'
    assert len(held) >= 10
    err = np.array(held) - REFERENCE_DEG
    assert float(np.sqrt(np.mean(err ** 2))) < 1.0, held
    assert bridge.alive and controller.alive
    # The controller stops: the bridge's heartbeat stops, PX4 fails safe and applies nothing.
    assert controller.sigint() == 0
    stopped = len(standin.log)
    probe.wait_until(lambda: standin.failsafes == 1, 5.0, 'offboard failsafe')
    probe.spin_for(1.0)
    after = standin.log[stopped:]
    out = next(i for i, s in enumerate(after) if not s.offboard)
    assert all(s.dD_deg == 0.0 and not s.offboard for s in after[out:])
    # Out of offboard within command_timeout_s (0.5) + PX4's 0.5 s + a heartbeat and a sample.
    assert after[out].t_s - standin.log[stopped - 1].t_s < 0.5 + 0.5 + 0.1 + 0.2 + 0.5
    assert bridge.sigint() == 0


@pytest.mark.parametrize('param, needle', [
    ('left_servo:=9', '0 <= left_servo < 8 failed (left_servo = 9)'),
    ('offboard_rate_hz:=1.0', '2 < offboard_rate_hz <= 100 (PX4 needs > 2 Hz) failed'),
    ('right_servo:=0', 'left_servo and right_servo must differ'),
])
def test_bad_start_up_parameter_is_one_line_and_exit_1(param, needle):
    from support.ros import ros_env
    res = subprocess.run([sys.executable, '-m', 'p15035_autopilot.cli.entry', 'px4_bridge',
                          '--ros-args', '-p', param], capture_output=True, text=True,
                         timeout=120, env={**os.environ, **ros_env(DOMAIN)})
    assert res.returncode == 1
    lines = [line for line in res.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith('px4_bridge: ') and needle in lines[0], lines

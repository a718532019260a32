"""msg_adapters.ros: frames, units, stamps and rejection of bad messages."""

import math

import numpy as np
import pytest

pytest.importorskip('sensor_msgs', reason='ROS 2 message packages (ros-sensor-msgs) missing')

from msg_adapters import ros as a  # noqa: E402, I100
from sensor_msgs.msg import Imu, JointState  # noqa: E402


@pytest.mark.parametrize('roll, psi', [(0.0, 0.0), (10.0, 8.0), (-25.0, -170.0),
                                       (45.0, 179.0), (1e-9, -1e-9)])
def test_attitude_round_trip_through_imu(roll, psi):
    msg = a.attitude_to_imu(roll, psi, 1_234_000_000)
    phi, psi_back = a.imu_to_attitude(msg)
    assert phi == pytest.approx(roll, abs=1e-12)
    assert a.wrap_180(psi_back - psi) == pytest.approx(0.0, abs=1e-12)
    assert a.stamp_to_ns(msg.header.stamp) == 1_234_000_000


def test_positive_roll_is_right_wing_down_in_flu():
    x, y, z, w = a.attitude_to_quaternion(30.0, 0.0)
    from scipy.spatial.transform import Rotation
    left_wing = Rotation.from_quat([x, y, z, w]).apply([0.0, 1.0, 0.0])  # FLU +y in ENU
    assert left_wing[2] > 0.4  # left wing up, right wing down


def test_positive_psi_is_clockwise_so_enu_yaw_decreases():
    yaw0 = a.psi_deg_to_enu_yaw(0.0)
    yaw1 = a.psi_deg_to_enu_yaw(10.0)
    assert yaw0 == pytest.approx(math.pi / 2)          # psi = 0 faces north
    assert yaw1 == pytest.approx(yaw0 - math.radians(10.0))
    # psi is the NED yaw (compass heading): ENU = pi/2 - NED.
    assert a.psi_deg_to_enu_yaw(90.0) == pytest.approx(0.0, abs=1e-12)  # east


@pytest.mark.parametrize('q', [(math.nan, 0, 0, 1), (0, math.inf, 0, 1), (0, 0, 0, 0),
                               (1e-9, 0, 0, 0)])
def test_bad_quaternion_is_refused_with_a_clear_error(q):
    msg = Imu()
    msg.orientation.x, msg.orientation.y, msg.orientation.z, msg.orientation.w = map(float, q)
    with pytest.raises(a.InvalidAttitude, match='finite|normalised'):
        a.imu_to_attitude(msg)


def test_unnormalised_quaternion_is_normalised():
    q = 3.0 * a.attitude_to_quaternion(12.0, 34.0)
    phi, psi = a.quaternion_to_attitude(q)
    assert (phi, psi) == (pytest.approx(12.0), pytest.approx(34.0))


def test_stamp_ns_round_trip_is_exact():
    for ns in (0, 1, 200_000_000, 79_800_000_000, 2**40 + 7):
        assert a.stamp_to_ns(a.ns_to_stamp(ns)) == ns
    with pytest.raises(ValueError):
        a.ns_to_stamp(-1)


def test_joint_state_round_trip_and_rejection():
    msg = a.elevons_to_joint_state(3.0, -2.0, 5)
    assert list(msg.name) == ['left_elevon', 'right_elevon']
    assert list(msg.position) == pytest.approx([math.radians(3.0), math.radians(-2.0)])
    assert a.joint_state_to_elevons(msg) == (pytest.approx(3.0), pytest.approx(-2.0))
    swapped = JointState(name=['right_elevon', 'left_elevon'], position=[0.1, 0.2])
    left, right = a.joint_state_to_elevons(swapped)
    assert (left, right) == (pytest.approx(math.degrees(0.2)), pytest.approx(math.degrees(0.1)))
    with pytest.raises(a.InvalidCommand, match='finite'):
        a.joint_state_to_elevons(JointState(name=['left_elevon', 'right_elevon'],
                                            position=[math.nan, 0.0]))
    with pytest.raises(a.InvalidCommand, match='right_elevon'):
        a.joint_state_to_elevons(JointState(name=['left_elevon'], position=[0.0]))
    with pytest.raises(a.InvalidCommand):
        a.elevons_to_joint_state(math.inf, 0.0, 0)


def test_float64_refuses_non_finite_and_converts_units():
    assert a.deg_to_float64(180.0).data == pytest.approx(math.pi)
    with pytest.raises(ValueError):
        a.deg_to_float64(math.nan)


def test_diagnostic_array_levels_and_values():
    values = [('law', 'mrsmc'), ('saturated', False)]
    arr = a.diagnostic_array(7, 'n', 'hw', 'ERROR', 'neutral: stale', values)
    assert arr.status[0].level == a.LEVELS['ERROR']
    assert a.diagnostic_values(arr) == {'law': 'mrsmc', 'saturated': 'False'}
    assert np.isclose(a.stamp_to_ns(arr.header.stamp), 7)


def test_closed_form_quaternions_equal_scipy():
    """The per-message closed forms are scipy's Z-Y-X conversions, to rounding."""
    from scipy.spatial.transform import Rotation
    rng = np.random.default_rng(3)
    for roll, psi, pitch in zip(rng.uniform(-180, 180, 200), rng.uniform(-360, 360, 200),
                                rng.uniform(-80, 80, 200)):
        q = a.attitude_to_quaternion(roll, psi, pitch)
        yaw = a.psi_deg_to_enu_yaw(psi)
        ref = Rotation.from_euler('ZYX', [yaw, math.radians(pitch), math.radians(roll)])
        same = ref.as_quat()
        assert np.allclose(q, same, atol=1e-14) or np.allclose(q, -same, atol=1e-14)
        q_other = Rotation.from_euler('ZYX', rng.uniform(-3, 3, 3) * [1, 0.45, 1]).as_quat()
        yaw_ref, _, roll_ref = Rotation.from_quat(q_other).as_euler('ZYX')
        phi, psi_back = a.quaternion_to_attitude(q_other)
        assert phi == pytest.approx(math.degrees(roll_ref), abs=1e-10)
        assert a.wrap_180(psi_back - a.enu_yaw_to_psi_deg(yaw_ref)) == pytest.approx(0, abs=1e-10)


def test_imu_message_is_refilled_in_place():
    msg = a.attitude_to_imu(5.0, 10.0, 1, frame_id='imu_link')
    again = a.attitude_to_imu(-7.0, 20.0, 2_000_000_000, msg=msg)
    assert again is msg and msg.header.frame_id == 'imu_link'
    assert a.stamp_to_ns(msg.header.stamp) == 2_000_000_000
    assert a.imu_to_attitude(msg) == (pytest.approx(-7.0), pytest.approx(20.0))
    assert msg.angular_velocity_covariance[0] == -1.0

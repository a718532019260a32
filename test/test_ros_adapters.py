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


@pytest.mark.parametrize('q, why', [
    ((math.nan, 0, 0, 1), 'finite'), ((0, math.inf, 0, 1), 'finite'),
    ((0, 0, 0, 0), 'normalised'), ((1e-9, 0, 0, 0), 'norm'), ((5e-324, 0, 0, 0), 'norm'),
    ((1e308, 0, 0, 0), 'norm'), ((1e308, 1e308, 1e308, 1e308), 'norm'),
    ((0, 0, 0, 3.0), 'norm'), ((0, 0, 0, 0.5), 'norm')])
def test_bad_quaternion_is_refused_with_a_clear_error(q, why):
    msg = Imu()
    msg.orientation.x, msg.orientation.y, msg.orientation.z, msg.orientation.w = map(float, q)
    with pytest.raises(a.InvalidAttitude, match=why):
        a.imu_to_attitude(msg)


def test_nearly_unit_quaternion_is_normalised():
    for scale in (0.95, 1.0 + 1e-7, 1.08):
        q = scale * a.attitude_to_quaternion(12.0, 34.0)
        phi, psi = a.quaternion_to_attitude(q)
        assert (phi, psi) == (pytest.approx(12.0), pytest.approx(34.0))


@pytest.mark.parametrize('scale', [1e308, 1e200, 1e-3])
def test_scaled_norm_judges_a_finite_quaternion_by_its_direction(scale):
    """(1e308, 0, 0, 0) points like (1, 0, 0, 0): a 180 deg roll, not a level attitude."""
    q = a.normalised_quaternion(scale, 0.0, 0.0, 0.0, norm_tolerance=None)
    assert q == (1.0, 0.0, 0.0, 0.0)
    assert abs(a.quaternion_to_attitude(q)[0]) == pytest.approx(180.0)
    unit = np.array(a.attitude_to_quaternion(-20.0, 50.0))
    big = unit * scale / np.max(np.abs(unit))
    assert np.allclose(a.normalised_quaternion(*big, norm_tolerance=None), unit, atol=1e-15)
    phi, psi = a.quaternion_to_attitude(big, norm_tolerance=None)
    assert (phi, psi) == (pytest.approx(-20.0), pytest.approx(50.0))


def test_stamp_ns_round_trip_is_exact():
    for ns in (0, 1, 200_000_000, 79_800_000_000, 2**40 + 7, a.STAMP_NS_MAX):
        assert a.stamp_to_ns(a.ns_to_stamp(ns)) == ns
    for bad in (-1, a.STAMP_NS_MAX + 1, (2**31 - 1) * 10**9 + 2**32 - 1):
        with pytest.raises(ValueError, match='ns <='):
            a.ns_to_stamp(bad)


def test_outgoing_stamp_is_always_a_valid_time():
    assert a.valid_stamp_ns(5, 7) == 5
    assert a.valid_stamp_ns(-5_000_000_000, 7) == 7
    assert a.valid_stamp_ns(a.STAMP_NS_MAX + 1, 7) == 7
    assert a.valid_stamp_ns(-1, -3) == 0
    assert a.valid_stamp_ns(a.STAMP_NS_MAX + 1, a.STAMP_NS_MAX + 9) == a.STAMP_NS_MAX
    stamp = a.ns_to_stamp(a.valid_stamp_ns(2**80, 2**80))
    assert 0 <= stamp.sec <= 2**31 - 1 and 0 <= stamp.nanosec < 10**9


NOW = 1_700_000_000 * 10**9  # a wall clock [ns]


@pytest.mark.parametrize('sec, nanosec, last, why', [
    (-5, 0, None, 'sec >= 0'), (-1, 999_999_999, None, 'sec >= 0'),
    (2**31 - 1, 2**32 - 1, None, 'nanosec < 1e9'), (0, 10**9, None, 'nanosec < 1e9'),
    (0, 0, None, 'zero'), (NOW // 10**9 + 2, 0, None, 'ahead'),
    (2**31 - 1, 0, None, 'ahead'), (NOW // 10**9 - 61, 0, None, 'behind'),
    (NOW // 10**9, 0, NOW + 1, 'backwards')])
def test_bad_incoming_stamp_is_refused_naming_the_condition(sec, nanosec, last, why):
    from builtin_interfaces.msg import Time
    with pytest.raises(a.InvalidStamp, match=why):
        a.check_stamp(Time(sec=sec, nanosec=nanosec), NOW, last)


def test_plausible_incoming_stamps_are_accepted():
    from builtin_interfaces.msg import Time
    assert a.check_stamp(Time(sec=NOW // 10**9, nanosec=5), NOW, NOW) == NOW + 5
    assert a.check_stamp(Time(sec=NOW // 10**9 - 59, nanosec=0), NOW) == NOW - 59 * 10**9
    assert a.check_stamp(Time(sec=NOW // 10**9, nanosec=0), NOW, NOW) == NOW  # repeated
    # Sim time: stamp 0 at t = 0 is step 0; before the first /clock the window is unknown.
    assert a.check_stamp(Time(sec=0, nanosec=0), 0) == 0
    assert a.check_stamp(Time(sec=400, nanosec=0), 0, clock_known=False) == 400 * 10**9
    with pytest.raises(a.InvalidStamp, match='sec >= 0'):
        a.check_stamp(Time(sec=-1, nanosec=0), 0, clock_known=False)


def test_reference_values_are_checked():
    from std_msgs.msg import Float64
    assert a.reference_rad(Float64(data=0.5)) == 0.5
    assert a.reference_rad(Float64(data=-7.0)) == -7.0  # beyond limits: the node's check
    for bad, why in ((math.nan, 'finite'), (math.inf, 'finite'), (-math.inf, 'finite'),
                     (1e300, 'rad'), (-2e6, 'rad')):
        with pytest.raises(a.InvalidReference, match=why):
            a.reference_rad(Float64(data=bad))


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

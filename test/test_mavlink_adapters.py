"""Test the MAVLink adapters (pure logic, no processes).

Frames, the four output encodings and their decoders, signing guard (key files and
link state: test_mavlink_link.py).
"""

import math
import os

os.environ.setdefault('MAVLINK20', '1')

from msg_adapters import mavlink as m  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from support.mavlink import mavlink, raw_frame  # noqa: E402


# ----------------------------------------------------------------------------- frames
def enu_euler(roll, pitch, yaw):
    yaw_enu, pitch_flu, roll_flu = m.ned_frd_to_enu_flu(roll, pitch, yaw).as_euler('ZYX')
    return roll_flu, pitch_flu, yaw_enu


def test_north_is_enu_yaw_half_pi_and_east_is_zero():
    assert enu_euler(0, 0, 0)[2] == pytest.approx(math.pi / 2)
    assert enu_euler(0, 0, math.pi / 2)[2] == pytest.approx(0.0, abs=1e-12)


def test_right_roll_keeps_sign_nose_up_pitch_flips_heading_right_lowers_enu_yaw():
    roll, pitch, yaw = enu_euler(0.3, 0.0, 0.0)
    assert roll == pytest.approx(0.3) and pitch == pytest.approx(0.0, abs=1e-12)
    assert enu_euler(0.0, 0.2, 0.0)[1] == pytest.approx(-0.2)
    # Heading 30 deg right of north: ENU yaw = pi/2 - 30 deg.
    assert enu_euler(0.0, 0.0, math.radians(30))[2] == pytest.approx(math.radians(60))


@pytest.mark.parametrize('seed', range(5))
def test_attitude_round_trip_and_ros_adapter_agree(seed):
    from msg_adapters.ros import quaternion_to_attitude
    rng = np.random.default_rng(seed)
    roll, pitch, yaw = rng.uniform(-1.2, 1.2), rng.uniform(-1.2, 1.2), rng.uniform(-3, 3)
    q = m.ned_frd_to_enu_flu(roll, pitch, yaw)
    back = m.enu_flu_to_ned_frd(q)
    assert back == pytest.approx((roll, pitch, yaw), abs=1e-9)
    r, p, y = enu_euler(roll, pitch, yaw)
    assert (r, p) == pytest.approx((roll, -pitch), abs=1e-9)
    assert math.remainder(y - (math.pi / 2 - yaw), 2 * math.pi) == pytest.approx(0.0, abs=1e-9)
    # The ROS side (msg_adapters.ros) reads the same roll and heading back.
    q0 = m.ned_frd_to_enu_flu(roll, 0.0, yaw).as_quat()
    phi_deg, psi_deg = quaternion_to_attitude(q0)
    assert phi_deg == pytest.approx(math.degrees(roll), abs=1e-9)
    assert math.radians(psi_deg) == pytest.approx(math.atan2(math.sin(yaw), math.cos(yaw)),
                                                  abs=1e-9)


def test_rates_frd_to_flu():
    assert m.frd_to_flu_rates(0.1, 0.2, 0.3) == (0.1, -0.2, -0.3)


def test_imu_from_attitude_stamps_converts_and_drops_bad_samples():
    from builtin_interfaces.msg import Time
    stamp = Time(sec=12, nanosec=34)
    good = mavlink.MAVLink_attitude_message(0, 0.2, 0.0, 0.0, 0.1, 0.2, 0.3)
    imu = m.imu_from_attitude(good, stamp)
    assert imu.header.stamp == stamp
    assert (imu.angular_velocity.x, imu.angular_velocity.y, imu.angular_velocity.z) == \
        pytest.approx((0.1, -0.2, -0.3))
    assert math.hypot(imu.orientation.x, imu.orientation.y, imu.orientation.z,
                      imu.orientation.w) == pytest.approx(1.0)
    for bad in ((math.nan, 0, 0, 0, 0, 0), (0, math.inf, 0, 0, 0, 0), (4.0, 0, 0, 0, 0, 0),
                (0, 2.0, 0, 0, 0, 0), (0, 0, 7.0, 0, 0, 0), (0, 0, 0, 100.0, 0, 0),
                (0, 0, 0, 0, 0, -math.nan)):
        assert m.imu_from_attitude(mavlink.MAVLink_attitude_message(0, *bad), stamp) is None
        assert m.attitude_problem(bad[0], bad[1], bad[2], bad[3:]) is not None


# ----------------------------------------------------------------------------- outputs
def round_trip(cfg, left, right):
    """Encode, pack to bytes, parse with a fresh pymavlink instance, decode."""
    out = {}
    for msg in m.encode(cfg, left, right, 1, 1):
        parser = mavlink.MAVLink(None)
        decoded = parser.decode(bytearray(raw_frame(msg, 1, 191)))
        s = m.decode(cfg, decoded)
        if s.left_deg is not None:
            out['left'] = s.left_deg
        if s.right_deg is not None:
            out['right'] = s.right_deg
    return out['left'], out['right']


OPTIONS = [{}, {'left_reversed': True}, {'right_reversed': True, 'left_trim_deg': 2.0},
           {'right_trim_deg': -3.0, 'rc_roll_reversed': True, 'rc_pitch_trim_deg': 1.5},
           {'rc_roll_trim_deg': 0.7, 'rc_pitch_reversed': False, 'pwm_min_us': 1100,
            'pwm_max_us': 1950, 'pwm_trim_us': 1520}]


@pytest.mark.parametrize('mode', m.OUTPUT_MODES)
@pytest.mark.parametrize('options', OPTIONS)
def test_each_mode_decodes_back_to_the_commanded_deflections(mode, options):
    cfg = m.output_config({'output_mode': mode, **options})
    # PWM quantises to 1 us: at most half a step of the coarsest channel.
    tol = 0.5 * 50.0 / 400 + 1e-6 if mode in ('rc_override', 'servo') else 1e-5
    for left, right in ((5.0, -3.0), (-12.5, 7.25), (0.0, 0.0), (20.0, 18.0), (-1.0, -24.0)):
        assert round_trip(cfg, left, right) == pytest.approx((left, right), abs=tol)


def test_limits_clamp_before_encoding():
    cfg = m.output_config({'output_mode': 'do_set_actuator', 'elevon_limit_deg': 10.0})
    assert round_trip(cfg, 30.0, -30.0) == pytest.approx((10.0, -10.0), abs=1e-5)
    with pytest.raises(ValueError):
        m.encode(cfg, math.nan, 0.0, 1, 1)


def test_rc_override_signs_pwm_and_ignore_channels():
    cfg = m.output_config({'output_mode': 'rc_override'})
    (msg,) = m.encode(cfg, 5.0, -5.0, 1, 1)  # dD = +10 (roll right), dA = 0
    assert msg.chan1_raw == 1500 + round(10 / 50 * 500)  # roll right = high PWM
    assert msg.chan2_raw == 1500
    assert all(getattr(msg, f'chan{c}_raw') == 65535 for c in range(3, 19))
    (msg,) = m.encode(cfg, 5.0, 5.0, 1, 1)  # dA = +5: trailing edges down = nose down
    assert msg.chan1_raw == 1500 and msg.chan2_raw == 1500 - 100  # stick forward = low PWM
    cfg = m.output_config({'output_mode': 'rc_override', 'rc_roll_reversed': True})
    assert m.encode(cfg, 5.0, -5.0, 1, 1)[0].chan1_raw == 1400


def test_rc_release_values_follow_the_spec_for_low_and_high_channels():
    cfg = m.output_config({'rc_roll_channel': 1, 'rc_pitch_channel': 12})
    rel = m.rc_release(cfg, 1, 1)
    assert rel.chan1_raw == 0 and rel.chan12_raw == 65534  # release: 0 on 1-8, 65534 on 9-18
    assert rel.chan2_raw == 65535 and rel.chan18_raw == 65535
    assert m.decode(cfg, rel).released
    ignore = mavlink.MAVLink_rc_channels_override_message(1, 1, *([65535] * 18))
    assert m.decode(cfg, ignore) is None


def test_do_set_actuator_fields():
    cfg = m.output_config({'output_mode': 'do_set_actuator', 'actuator_set_index': 1,
                           'actuator_left': 3, 'actuator_right': 4})
    (msg,) = m.encode(cfg, 12.5, -25.0, 1, 1)
    assert msg.command == 187 and msg.param7 == 1.0
    assert (msg.param3, msg.param4) == pytest.approx((0.5, -1.0))
    assert all(math.isnan(v) for v in (msg.param1, msg.param2, msg.param5, msg.param6))
    other_set = mavlink.MAVLink_command_long_message(1, 1, 187, 0, 0, 0, 0.5, 0.5, 0, 0, 2)
    assert m.decode(cfg, other_set) is None


def test_servo_and_actuator_control_target_fields():
    cfg = m.output_config({'output_mode': 'servo', 'servo_left': 5, 'servo_right': 6,
                           'left_reversed': True})
    a, b = m.encode(cfg, 12.5, 12.5, 1, 1)
    assert (a.command, a.param1, a.param2) == (183, 5.0, 1250.0)  # reversed: low PWM
    assert (b.param1, b.param2) == (6.0, 1750.0)
    cfg = m.output_config({'output_mode': 'actuator_control_target', 'control_group': 3,
                           'control_left': 4, 'control_right': 5})
    (c,) = m.encode(cfg, -12.5, 25.0, 1, 1)
    assert c.group_mlx == 3 and c.controls[4] == pytest.approx(-0.5) and c.controls[5] == 1.0


def test_bad_output_configs_are_refused():
    for bad in ({'output_mode': 'mavros'}, {'rc_roll_channel': 2, 'rc_pitch_channel': 2},
                {'pwm_min_us': 1600}, {'actuator_left': 7}, {'left_trim_deg': 30.0},
                {'no_such_param': 1}):
        with pytest.raises(ValueError):
            m.output_config(bad)


def test_decoders_never_raise_on_hostile_values():
    cfg = m.output_config({})
    bad = (math.nan, math.inf, -math.inf, 1e30, -1e30)
    for v in bad:
        for cmd in (183, 187):
            msg = mavlink.MAVLink_command_long_message(1, 1, cmd, 0, v, v, v, v, v, v, v)
            s = m.decode(cfg, msg)
            assert s is None or all(x is None or math.isfinite(x)
                                    for x in (s.left_deg, s.right_deg))
        act = mavlink.MAVLink_set_actuator_control_target_message(0, 0, 1, 1, [v] * 8)
        s = m.decode(cfg, act)
        assert s.left_deg is None and s.right_deg is None

"""Test the whole chain as separate processes: roll tracks and regulates.

sim_vehicle <-> MAVLink 2 (UDP, signed) <-> mavlink_bridge <-> ROS 2 <-> controller
(+ reference).
"""

from p15035_autopilot.cli.mavlink_demo import run
import pytest

# ros: starts rclpy nodes or DDS participants; slow: takes more than about 20 s
pytestmark = [pytest.mark.ros, pytest.mark.slow]


def test_roll_tracks_the_square_wave_through_mavlink(tmp_path):
    report = run(24.0, tmp_path, law='mrsmc', mode='rc_override', reference='square:10:8',
                 domain_id=63)
    assert set(report['exit_codes'].values()) == {0}, report
    assert report['edges'] >= 3 and report['settled_samples'] >= 20, report
    assert report['rms_error_deg'] < 0.6 and report['max_abs_error_deg'] < 1.5, report


def test_dsmc_regulates_through_mavlink_with_do_set_actuator(tmp_path):
    report = run(16.0, tmp_path, law='dsmc', mode='do_set_actuator', reference='none',
                 domain_id=64, x0='10,0,0,0')
    assert set(report['exit_codes'].values()) == {0}, report
    assert report['samples'] >= 40, report
    assert report['final_max_abs_error_deg'] < 0.5, report

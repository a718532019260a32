"""Test sim_vehicle over real UDP on 127.0.0.1.

Heartbeat, ATTITUDE rate, the four output modes, signing (unsigned, wrong key, replay
rejected; right key accepted), fuzzing.
"""

import math
import os
import socket
import subprocess
import sys
import time

import pytest
from support.mavlink import (
    free_udp_port, gcs, mavlink, raw_frame, REPO, sim_vehicle, wait_for, write_key)

# slow: takes more than about 20 s
pytestmark = pytest.mark.slow

KEY = bytes(range(100, 132))
WRONG_KEY = bytes(range(32))


class Ground:
    """The test's ground station: reads sim_vehicle's telemetry, sends commands."""

    def __init__(self, port, key=None):
        self.conn = gcs(port, key=key)
        self.values, self.attitudes, self.acks, self.heartbeats = {}, [], [], []

    def poll(self):
        self.conn.select(0.02)
        while True:
            msg = self.conn.recv_msg()
            if msg is None:
                return
            kind = msg.get_type()
            if kind == 'NAMED_VALUE_FLOAT':
                self.values[msg.name] = msg.value
                self.values.setdefault('_updates', 0)
                self.values['_updates'] += 1
            elif kind == 'ATTITUDE':
                self.attitudes.append((time.monotonic(), msg))
            elif kind == 'COMMAND_ACK':
                self.acks.append(msg)
            elif kind == 'HEARTBEAT':
                self.heartbeats.append(msg)

    def settle(self, seconds):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.poll()

    def wait(self, predicate, timeout_s=5.0):
        return wait_for(predicate, timeout_s, poll=self.poll)

    def sim_address(self):
        (address,) = self.conn.clients  # udpin: every peer heard; only the sim so far
        return address

    def send(self, msg):
        self.conn.mav.send(msg)


@pytest.fixture
def vehicle(request, tmp_path):
    """Start sim_vehicle with the args of the test's parametrisation, and a Ground peer."""
    extra, key = getattr(request, 'param', ((), None))
    port = free_udp_port()
    args = list(extra)
    if key is not None:
        args += ['--signing-key-file', str(write_key(tmp_path / 'key', key))]
    proc = sim_vehicle(port, '--speedup', '2', *args)
    ground = Ground(port, key=key)
    try:
        assert ground.wait(lambda: ground.heartbeats, 10.0), proc.output()
        yield proc, ground
    finally:
        assert proc.stop() == 0, proc.output()
        ground.conn.close()


def test_heartbeat_is_a_fixed_wing_autopilot_and_attitude_rate_is_honoured(vehicle):
    proc, ground = vehicle
    hb = ground.heartbeats[0]
    assert (hb.type, hb.autopilot) == (mavlink.MAV_TYPE_FIXED_WING,
                                       mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA)
    ground.settle(0.5)
    assert not ground.attitudes  # nothing streamed until asked
    # 25 Hz asked (in simulated time; sim runs at x2 -> 50 per wall second).
    ground.send(mavlink.MAVLink_command_long_message(1, 1, 511, 0, 30, 40000, 0, 0, 0, 0, 0))
    assert ground.wait(lambda: any(a.command == 511 and a.result == 0 for a in ground.acks))
    ground.settle(0.3)
    ground.attitudes.clear()
    ground.settle(2.0)
    rate = len(ground.attitudes) / 2.0
    assert 40 <= rate <= 60, rate
    # Unknown commands (here NAV_TAKEOFF, 22) are answered, not ignored.
    ground.send(mavlink.MAVLink_command_long_message(1, 1, 22, 0, 0, 0, 0, 0, 0, 0, 0))
    assert ground.wait(lambda: any(a.command == 22 and a.result == 3 for a in ground.acks))
    # Armed in MANUAL from the start; ARM_DISARM (400) disarms, and the heartbeat says so.
    armed = mavlink.MAV_MODE_FLAG_SAFETY_ARMED
    assert hb.base_mode & armed and hb.custom_mode == 0
    ground.send(mavlink.MAVLink_command_long_message(1, 1, 400, 0, 0, 0, 0, 0, 0, 0, 0))
    assert ground.wait(lambda: any(a.command == 400 and a.result == 0 for a in ground.acks))
    assert ground.wait(lambda: not ground.heartbeats[-1].base_mode & armed)


MODES = {
    'rc_override': lambda: mavlink.MAVLink_rc_channels_override_message(
        1, 1, 1600, 1500, *([65535] * 16)),  # roll +100 us = dD +10 deg
    'do_set_actuator': lambda: mavlink.MAVLink_command_long_message(
        1, 1, 187, 0, 0.2, -0.2, math.nan, math.nan, math.nan, math.nan, 0),
    'actuator_control_target': lambda: mavlink.MAVLink_set_actuator_control_target_message(
        0, 0, 1, 1, [0.2, -0.2, 0, 0, 0, 0, 0, 0]),
    'servo': None,
}


@pytest.mark.parametrize('mode', list(MODES))
def test_each_output_mode_moves_the_plant_the_right_way(vehicle, mode):
    proc, ground = vehicle
    ground.send(mavlink.MAVLink_command_long_message(1, 1, 511, 0, 30, 200000, 0, 0, 0, 0, 0))
    ground.wait(lambda: 'cmds' in ground.values)
    if mode == 'servo':
        for servo, pwm in ((1, 1600), (2, 1400)):  # +-0.2 of 25 deg = +-5 deg each
            ground.send(mavlink.MAVLink_command_long_message(1, 1, 183, 0, servo, pwm,
                                                             0, 0, 0, 0, 0))
    else:
        ground.send(MODES[mode]())
    # dL = +5, dR = -5 -> dD = +10 deg: the plant rolls right (positive phi).
    assert ground.wait(lambda: ground.values.get('dD') == pytest.approx(10.0, abs=0.01)), \
        ground.values
    ground.settle(1.0)
    assert ground.attitudes[-1][1].roll > math.radians(2.0)


def test_rc_override_lapses_after_rc_override_time_and_release_works(vehicle):
    proc, ground = vehicle
    ground.wait(lambda: 'dD' in ground.values)
    ground.send(MODES['rc_override']())
    assert ground.wait(lambda: ground.values.get('dD') == pytest.approx(10.0, abs=0.01))
    # default --rc-override-time-s 3 s of wall time
    t0 = time.monotonic()
    assert ground.wait(lambda: ground.values.get('dD') == 0.0, 5.0)
    assert 2.5 < time.monotonic() - t0 < 3.8
    ground.send(MODES['rc_override']())
    assert ground.wait(lambda: ground.values.get('dD') == pytest.approx(10.0, abs=0.01))
    ground.send(mavlink.MAVLink_rc_channels_override_message(1, 1, 0, 0, *([65535] * 16)))
    assert ground.wait(lambda: ground.values.get('dD') == 0.0, 1.0)


@pytest.mark.parametrize('vehicle', [((), KEY)], indirect=True)
def test_with_signing_a_sender_without_the_key_changes_nothing(vehicle):
    proc, ground = vehicle
    ground.send(mavlink.MAVLink_command_long_message(1, 1, 511, 0, 30, 200000, 0, 0, 0, 0, 0))
    assert ground.wait(lambda: ground.attitudes and 'cmds' in ground.values)
    attacker = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    target = ground.sim_address()
    try:
        forged = [
            raw_frame(MODES['rc_override'](), 255, 190),  # unsigned
            raw_frame(MODES['do_set_actuator'](), 255, 190),
            raw_frame(MODES['do_set_actuator'](), 255, 190, key=WRONG_KEY),  # wrong key
            raw_frame(MODES['actuator_control_target'](), 255, 190, key=WRONG_KEY),
        ]
        for _ in range(5):
            for frame in forged:
                attacker.sendto(frame, target)
            ground.settle(0.1)
        ground.settle(1.0)
        v = ground.values
        assert v['cmds'] == 0 and v['dD'] == 0.0
        assert v['rej_unsig'] >= 10 and v['rej_sig'] >= 10
        assert max(abs(a.roll) for _, a in ground.attitudes) == 0.0
        # The right key is accepted (from any socket) ...
        good = raw_frame(MODES['do_set_actuator'](), 255, 190, key=KEY)
        attacker.sendto(good, target)
        assert ground.wait(lambda: ground.values['cmds'] == 1 and ground.values['dD'] > 9.9)
        # ... a newer command moves the surfaces back ...
        back = mavlink.MAVLink_command_long_message(1, 1, 187, 0, 0.0, 0.0, math.nan,
                                                    math.nan, math.nan, math.nan, 0)
        attacker.sendto(raw_frame(back, 255, 190, key=KEY), target)
        assert ground.wait(lambda: ground.values['cmds'] == 2 and ground.values['dD'] == 0.0)
        # ... and replaying the captured first frame is rejected.
        for _ in range(3):
            attacker.sendto(good, target)
        assert ground.wait(lambda: ground.values['rej_replay'] >= 3)
        ground.settle(0.5)
        assert ground.values['cmds'] == 2 and ground.values['dD'] == 0.0
    finally:
        attacker.close()


def test_garbage_and_hostile_frames_do_not_kill_the_vehicle(vehicle):
    proc, ground = vehicle
    ground.wait(lambda: 'bad' in ground.values)
    import random
    rnd = random.Random(4)
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        for i in range(300):
            if i % 3 == 0:
                data = bytes(rnd.getrandbits(8) for _ in range(rnd.randint(1, 300)))
            elif i % 3 == 1:  # a valid frame, truncated or bit-flipped
                frame = bytearray(raw_frame(MODES['rc_override'](), 255, 190))
                frame[rnd.randrange(len(frame))] ^= 1 << rnd.randrange(8)
                data = bytes(frame[:rnd.randint(1, len(frame))])
            else:  # well-formed but hostile values
                data = raw_frame(mavlink.MAVLink_command_long_message(
                    1, 1, rnd.choice([183, 187, 511]), 0, math.nan, math.inf, -math.inf,
                    1e30, math.nan, 0, rnd.choice([0, math.nan])), 255, 190)
            s.sendto(data, ground.sim_address())
        ground.settle(1.0)
        assert proc.alive()
        assert ground.values['bad'] > 50
        assert ground.values['dD'] == 0.0 and math.isfinite(ground.values['dD'])
    finally:
        s.close()


@pytest.mark.parametrize('args', [['--speedup', '0'], ['--speedup', 'nan'], ['--x0', '1,2'],
                                  ['--autopilot', 'inav'], ['--system-id', '0'],
                                  ['--url', 'carrier-pigeon:1']])
def test_bad_arguments_give_usage_and_exit_2(args):
    proc = subprocess.run([sys.executable, '-m', 'p15035_autopilot.cli.sim_vehicle', *args,
                           '--duration-s', '1'], cwd=REPO, capture_output=True, text=True,
                          timeout=30)
    assert proc.returncode == 2, proc.stderr
    assert 'usage: sim_vehicle' in proc.stderr and 'Traceback' not in proc.stderr


def test_group_readable_key_file_refused_by_sim_vehicle(tmp_path):
    path = write_key(tmp_path / 'key', KEY, 0o640)
    proc = subprocess.run([sys.executable, '-m', 'p15035_autopilot.cli.sim_vehicle',
                           '--signing-key-file', str(path), '--duration-s', '1'],
                          cwd=REPO, capture_output=True, text=True, timeout=30)
    assert proc.returncode == 2 and 'chmod 600' in proc.stderr
    assert KEY.hex() not in proc.stderr and 'Traceback' not in proc.stderr
    os.remove(path)

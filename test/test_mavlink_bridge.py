"""Test mavlink_bridge against a scripted MAVLink vehicle over real UDP and real DDS.

ATTITUDE -> imu frames, link loss and recovery timing, override release, signing,
fuzzing, bad configuration.
"""

import math
import random
import socket
import time

from msg_adapters.mavlink import attitude_problem
import pytest
from support.mavlink import bridge, free_udp_port, mavlink, mavutil, raw_frame, write_key
from support.mavlink_ros import Probe

# ros: starts rclpy nodes or DDS participants; slow: takes more than about 20 s
pytestmark = [pytest.mark.ros, pytest.mark.slow]

DOMAIN_ID = 60
KEY = bytes(range(7, 39))


@pytest.fixture(scope='module')
def probe():
    p = Probe(DOMAIN_ID)
    try:
        yield p
    finally:
        p.close()


class Vehicle:
    """A scripted autopilot (sysid 1, compid 1) that the bridge talks to."""

    def __init__(self, port: int, key: bytes | None = None) -> None:
        self.conn = mavutil.mavlink_connection(f'udpout:127.0.0.1:{port}', source_system=1,
                                               source_component=1)
        if key is not None:
            self.conn.setup_signing(key, sign_outgoing=True,
                                    allow_unsigned_callback=lambda *_: False)
        self.received = []  # (time, message)
        self.beating = True
        self.next_hb = 0.0

    def heartbeat(self) -> None:
        # Armed (128) in MANUAL (custom mode 0): the bridge may command.
        self.conn.mav.heartbeat_send(mavlink.MAV_TYPE_FIXED_WING,
                                     mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA,
                                     1 | mavlink.MAV_MODE_FLAG_SAFETY_ARMED, 0, 4)

    def attitude(self, roll, pitch=0.0, yaw=0.0, rates=(0.0, 0.0, 0.0)) -> bytes:
        msg = mavlink.MAVLink_attitude_message(0, roll, pitch, yaw, *rates)
        buf = msg.pack(self.conn.mav)
        self.conn.write(buf)
        return bytes(buf)

    def poll(self, hb_period_s: float = 0.1) -> None:
        now = time.monotonic()
        if self.beating and now >= self.next_hb:
            self.heartbeat()
            self.next_hb = now + hb_period_s
        while True:
            msg = self.conn.recv_msg()
            if msg is None:
                return
            if msg.get_type() != 'BAD_DATA':
                self.received.append((time.monotonic(), msg))

    def of_type(self, kind: str, since: float = 0.0):
        return [(t, m) for t, m in self.received if m.get_type() == kind and t >= since]


def first_imu(probe, vehicle, *attitude, timeout_s=5.0) -> bytes:
    """Send an ATTITUDE every 0.2 s until an imu arrives; return the last frame sent.

    DDS matching may lag a new bridge.
    """
    end = time.monotonic() + timeout_s
    while time.monotonic() < end and not probe.imus:
        frame = vehicle.attitude(*attitude)
        until(probe, vehicle, lambda: probe.imus, 0.2)
    assert probe.imus, 'no imu published'
    return frame


def run(probe, vehicle, seconds, elevons=None):
    """Spin the probe and the vehicle together; publish elevons at 10 Hz if given."""
    end = time.monotonic() + seconds
    next_pub = 0.0
    while time.monotonic() < end:
        vehicle.poll()
        if elevons is not None and time.monotonic() >= next_pub:
            probe.publish_elevons(*elevons)
            next_pub = time.monotonic() + 0.1
        probe.spin(0.01)


def until(probe, vehicle, predicate, timeout_s, elevons=None):
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        run(probe, vehicle, 0.02, elevons)
        if predicate():
            return True
    return False


@pytest.fixture
def linked(request, probe, tmp_path):
    """(bridge process, vehicle) with the link up; params from the parametrisation."""
    params, key = getattr(request, 'param', ((), None))
    port = free_udp_port()
    extra = list(params)
    if key is None:
        extra.append('signing:=disabled')
    else:
        extra.append(f'signing_key_file:={write_key(tmp_path / "key", key)}')
    proc = bridge(port, DOMAIN_ID, 'link_timeout_s:=1.0', *extra)
    vehicle = Vehicle(port, key)
    probe.imus.clear()
    probe.diags.clear()
    try:
        assert probe.wait_subscribed(), proc.output()
        assert until(probe, vehicle, lambda: vehicle.of_type('COMMAND_LONG'), 10.0), \
            proc.output()
        yield proc, vehicle
    finally:
        assert proc.stop() == 0, proc.output()
        vehicle.conn.close()


def test_heartbeat_interval_request_and_attitude_to_imu_frames(probe, linked):
    proc, vehicle = linked
    (t, req), *_ = vehicle.of_type('COMMAND_LONG')
    assert (req.command, req.param1, req.param2) == (511, 30, pytest.approx(200000))
    assert until(probe, vehicle, lambda: vehicle.of_type('HEARTBEAT'), 3.0)
    hb = vehicle.of_type('HEARTBEAT')[0][1]
    assert (hb.type, hb.autopilot, hb.get_srcComponent()) == (18, 8, 191)
    t0 = time.time()
    first_imu(probe, vehicle, 0.3, 0.1, 0.0, (0.1, 0.2, 0.3))  # right roll, nose up, north
    imu = probe.imus[-1][1]
    from scipy.spatial.transform import Rotation
    o = imu.orientation
    yaw, pitch, roll = Rotation.from_quat([o.x, o.y, o.z, o.w]).as_euler('ZYX')
    assert (roll, pitch, yaw) == pytest.approx((0.3, -0.1, math.pi / 2), abs=1e-6)
    w = imu.angular_velocity
    assert (w.x, w.y, w.z) == pytest.approx((0.1, -0.2, -0.3), abs=1e-6)
    stamp = imu.header.stamp.sec + imu.header.stamp.nanosec * 1e-9
    assert t0 - 0.01 <= stamp <= time.time()
    # ATTITUDE from another system id or component is not published.
    n = len(probe.imus)
    other = mavutil.mavlink_connection(f'udpout:127.0.0.1:{vehicle.conn.destination_addr[1]}',
                                       source_system=2, source_component=1)
    other.mav.attitude_send(0, 1.0, 0, 0, 0, 0, 0)
    other.close()
    run(probe, vehicle, 0.5)
    assert len(probe.imus) == n


def test_link_loss_releases_override_within_the_timeout_and_recovers(probe, linked):
    proc, vehicle = linked
    # dL = +5, dR = -5: dD = +10 deg -> roll channel 1500 + 10/50*500 = 1600 us.
    assert until(probe, vehicle, lambda: vehicle.of_type('RC_CHANNELS_OVERRIDE'), 3.0,
                 (5.0, -5.0))
    ovr = vehicle.of_type('RC_CHANNELS_OVERRIDE')[-1][1]
    assert (ovr.chan1_raw, ovr.chan2_raw, ovr.chan3_raw) == (1600, 1500, 65535)
    assert until(probe, vehicle, lambda: probe.last_diag()[2].get('command_fresh') == 'True',
                 3.0, (5.0, -5.0))
    # Re-sent at command_rate_hz even when elevons arrive at 10 Hz: >= 10 per second.
    t1 = time.monotonic()
    run(probe, vehicle, 1.0, (5.0, -5.0))
    assert len(vehicle.of_type('RC_CHANNELS_OVERRIDE', t1)) >= 9
    # The vehicle falls silent.
    vehicle.beating = False
    last_hb = vehicle.next_hb - 0.1
    assert until(probe, vehicle, lambda: any(m.chan1_raw == 0 for _, m in vehicle.of_type(
        'RC_CHANNELS_OVERRIDE', last_hb)), 3.0, (5.0, -5.0))
    t_release = next(t for t, m in vehicle.of_type('RC_CHANNELS_OVERRIDE', last_hb)
                     if m.chan1_raw == 0)
    assert 1.0 <= t_release - last_hb <= 1.0 + 0.25, t_release - last_hb
    run(probe, vehicle, 1.5, (5.0, -5.0))
    after = vehicle.of_type('RC_CHANNELS_OVERRIDE', t_release + 0.01)
    assert not after, 'commands sent while the link was lost'
    level, text, values = probe.last_diag()
    assert level == 2 and 'lost' in text and values['link_losses'] == '1'
    # Heartbeats return: commanding resumes and ATTITUDE is asked for again.
    vehicle.beating = True
    t_back = time.monotonic()
    assert until(probe, vehicle, lambda: vehicle.of_type('RC_CHANNELS_OVERRIDE', t_back), 2.0,
                 (5.0, -5.0))
    assert vehicle.of_type('RC_CHANNELS_OVERRIDE', t_back)[0][0] - t_back < 0.5
    assert vehicle.of_type('COMMAND_LONG', t_back)[0][1].command == 511
    assert until(probe, vehicle, lambda: probe.last_diag()[2].get('link') == 'up', 3.0,
                 (5.0, -5.0))
    assert probe.last_diag()[2]['link_recoveries'] == '1'
    # A stale controller command releases the override too (command_timeout_s 0.5).
    t_stop = time.monotonic()
    assert until(probe, vehicle, lambda: any(m.chan1_raw == 0 for _, m in vehicle.of_type(
        'RC_CHANNELS_OVERRIDE', t_stop)), 2.0)
    t_rel = next(t for t, m in vehicle.of_type('RC_CHANNELS_OVERRIDE', t_stop)
                 if m.chan1_raw == 0)
    assert t_rel - t_stop < 0.5 + 0.3


@pytest.mark.parametrize('linked', [((), KEY)], indirect=True)
def test_signing_rejects_unsigned_wrong_key_and_replay(probe, linked):
    proc, vehicle = linked
    genuine_old = first_imu(probe, vehicle, -0.5)  # captured by "an attacker"
    run(probe, vehicle, 0.3)
    target = ('127.0.0.1', vehicle.conn.destination_addr[1])
    attacker = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        evil = mavlink.MAVLink_attitude_message(0, 1.0, 0, 0, 0, 0, 0)
        for _ in range(5):
            vehicle.attitude(0.2)
            attacker.sendto(raw_frame(evil, 1, 1), target)  # unsigned
            attacker.sendto(raw_frame(evil, 1, 1, key=bytes(32)), target)  # wrong key
            attacker.sendto(genuine_old, target)  # replay
            run(probe, vehicle, 0.1, (1.0, -1.0))
        assert until(probe, vehicle, lambda: int(probe.last_diag()[2].get(
            'replay_rejected', 0)) >= 5, 3.0, (1.0, -1.0))
        from scipy.spatial.transform import Rotation
        rolls = [Rotation.from_quat([m.orientation.x, m.orientation.y, m.orientation.z,
                                     m.orientation.w]).as_euler('ZYX')[2] for _, m in probe.imus]
        first = next(i for i, r in enumerate(rolls) if abs(r - 0.2) < 1e-6)
        assert all(r == pytest.approx(-0.5, abs=1e-6) for r in rolls[:first])
        assert all(r == pytest.approx(0.2, abs=1e-6) for r in rolls[first:])
        assert len(rolls) - first == 5
        values = probe.last_diag()[2]
        assert int(values['unsigned_rejected']) >= 5
        assert int(values['bad_signature_rejected']) >= 5
        assert int(values['signed_accepted']) >= 6
        # Everything the bridge sent was signed with the key (the vehicle rejects the rest).
        sent = [m for _, m in vehicle.received]
        assert sent and all(m.get_signed() for m in sent)
        assert vehicle.of_type('RC_CHANNELS_OVERRIDE')
    finally:
        attacker.close()
    assert KEY.hex() not in proc.output()


def test_fuzzed_bytes_and_bad_attitude_never_crash_or_reach_the_topic(probe, linked):
    proc, vehicle = linked
    target = ('127.0.0.1', vehicle.conn.destination_addr[1])
    rnd = random.Random(11)
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    hostile = (math.nan, math.inf, -math.inf, 1e9, -7.0, 3.5)
    expected_rejects = 0
    try:
        for i in range(600):
            kind = (0, 1, 3)[i % 3] if i < 450 else 2  # bad values last: garbage can
            # swallow the frame that follows it (the parser resynchronises on the stream)
            if kind == 0:
                data = bytes(rnd.getrandbits(8) for _ in range(rnd.randint(1, 280)))
            elif kind == 1:
                frame = bytearray(raw_frame(mavlink.MAVLink_attitude_message(
                    0, 0.1, 0, 0, 0, 0, 0), 1, 1))
                frame[rnd.randrange(len(frame))] ^= 1 << rnd.randrange(8)
                data = bytes(frame[:rnd.randint(1, len(frame))])
            elif kind == 2:
                fields = [rnd.choice(hostile) if rnd.random() < 0.5 else rnd.uniform(-1, 1)
                          for _ in range(6)]
                fields[rnd.randrange(6)] = rnd.choice(hostile)
                expected_rejects += attitude_problem(*fields[:3], fields[3:]) is not None
                data = raw_frame(mavlink.MAVLink_attitude_message(0, *fields), 1, 1)
            else:
                data = raw_frame(mavlink.MAVLink_heartbeat_message(
                    rnd.randrange(256), rnd.randrange(256), 0, 0, 0, 3), rnd.randrange(256),
                    rnd.randrange(256))
            s.sendto(data, target)
            if i % 10 == 0:  # paced: a burst would overflow the socket buffer
                run(probe, vehicle, 0.01)
        run(probe, vehicle, 1.5)
        assert proc.alive(), proc.output()
        for _, m in probe.imus:
            values = (m.orientation.x, m.orientation.y, m.orientation.z, m.orientation.w,
                      m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z)
            assert all(math.isfinite(v) for v in values)
        values = probe.last_diag()[2]
        assert int(values['bad_frames']) > 50
        # Every bad sample is rejected (the first may be swallowed by leftover garbage).
        assert expected_rejects - 1 <= int(values['attitude_rejected']) <= expected_rejects
        assert expected_rejects > 100
        assert values['link'] == 'up' and values['vehicle_system_id'] == '1'
        n = len(probe.imus)
        vehicle.attitude(0.25)
        assert until(probe, vehicle, lambda: len(probe.imus) > n, 3.0)
    finally:
        s.close()


@pytest.mark.parametrize('mode,params,needle', [
    (0o640, (), 'chmod 600'),
    (None, (), 'signing:=disabled'),
    (0o600, ('output_mode:=mavros',), 'output_mode'),
    (0o600, ('connection_url:=pigeon:1',), 'connection URL'),
])
def test_bad_configuration_exits_1_with_a_clear_message(tmp_path, mode, params, needle):
    extra = list(params)
    if mode is not None:
        extra.append(f'signing_key_file:={write_key(tmp_path / "key", KEY, mode)}')
    proc = bridge(free_udp_port(), DOMAIN_ID, *extra,
                  url=None if not any(p.startswith('connection_url') for p in params)
                  else params[0].split(':=')[1])
    deadline = time.monotonic() + 20
    while proc.alive() and time.monotonic() < deadline:
        time.sleep(0.05)
    out = proc.output()
    assert proc.stop() == 1, out
    assert needle in out and 'Traceback' not in out and KEY.hex() not in out

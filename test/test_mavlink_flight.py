"""sim_vehicle flying the JSBSim X8 (--plant jsbsim) and the flight demo's reference replay."""

import math
import time

from p15035_autopilot.model.references import parse_reference
from p15035_autopilot.runners.mavlink_flight import chain_reference, SampledReference
from support.mavlink import free_udp_port, gcs, mavlink, sim_vehicle, wait_for


def test_jsbsim_vehicle_streams_attitude_servos_and_status_at_50_hz():
    port = free_udp_port()
    proc = sim_vehicle(port, '--plant', 'jsbsim', '--rate-hz', '50', '--turbulence', 'light',
                       '--seed', '3', '--attitude-rate-hz', '50')
    conn = gcs(port)
    seen = {'ATTITUDE': [], 'ATTITUDE_QUATERNION': [], 'SERVO_OUTPUT_RAW': [],
            'SYS_STATUS': [], 'HEARTBEAT': []}

    def poll():
        conn.select(0.02)
        while (msg := conn.recv_msg()) is not None:
            if msg.get_type() in seen:
                seen[msg.get_type()].append((time.monotonic(), msg))
    try:
        assert wait_for(lambda: len(seen['ATTITUDE']) >= 20, 60.0, poll=poll), proc.output()
        t_end = time.monotonic() + 3.0
        wait_for(lambda: time.monotonic() > t_end, 5.0, poll=poll)
        hb = seen['HEARTBEAT'][-1][1]
        assert hb.type == mavlink.MAV_TYPE_FIXED_WING
        att = [m for _, m in seen['ATTITUDE']]
        # The trimmed X8 flies nose up (alpha 1.8 deg at gamma 0) with wings near level.
        pitch = [math.degrees(m.pitch) for m in att[-20:]]
        assert all(0.5 < p < 4.0 for p in pitch), pitch
        # 50 Hz: the boot times of consecutive samples are 20 ms apart.
        gaps = [b.time_boot_ms - a.time_boot_ms for a, b in zip(att[-40:], att[-39:])]
        assert 15 <= sorted(gaps)[len(gaps) // 2] <= 25, gaps
        quat = seen['ATTITUDE_QUATERNION'][-1][1]
        assert abs(quat.q1 ** 2 + quat.q2 ** 2 + quat.q3 ** 2 + quat.q4 ** 2 - 1) < 1e-5
        # With no command the surfaces hold the hold's dA (a few deg trailing edge down).
        servo = seen['SERVO_OUTPUT_RAW'][-1][1]
        assert servo.servo1_raw == servo.servo2_raw and 1500 < servo.servo1_raw < 1700
        status = seen['SYS_STATUS'][-1][1]
        assert status.onboard_control_sensors_health & mavlink.MAV_SYS_STATUS_AHRS
    finally:
        assert proc.stop() == 0, proc.output()
        conn.close()


def test_chain_reference_places_the_record_on_the_vehicle_steps(tmp_path):
    # Vehicle rows: the state after steps 1..6; the runner saw two hold samples first.
    phi = [0.5, 1.25, 2.0, 2.5, 3.0, 3.5]
    (tmp_path / 'vehicle.csv').write_text(
        'k,phi_deg\n' + ''.join(f'{k + 1},{v!r}\n' for k, v in enumerate(phi)))
    rows = [(0.0, 10.0), (0.0, 10.0), (1.25, 10.0), (2.0, -10.0), (2.5, -10.0), (3.0, -10.0),
            (3.5, 10.0)]
    (tmp_path / 'tracking.csv').write_text(
        't_s,roll_deg,roll_reference_deg\n'
        + ''.join(f'{0.2 * i},{r!r},{ref!r}\n' for i, (r, ref) in enumerate(rows)))
    like = parse_reference('square:10:20')
    ref = chain_reference(tmp_path / 'tracking.csv', tmp_path / 'vehicle.csv', 0.2, like)
    assert isinstance(ref, SampledReference)
    # The row with roll 1.25 is the state after step 2 (sample 2).
    assert [ref(0.2 * k) for k in range(7)] == [10.0, 10.0, 10.0, -10.0, -10.0, -10.0, 10.0]
    assert math.isclose(ref.duration_s, 7 * 0.2)
    assert ref(100.0) == 10.0 and ref.shape == 'square'
    (tmp_path / 'vehicle.csv').write_text('k,phi_deg\n1,99.0\n')
    assert chain_reference(tmp_path / 'tracking.csv', tmp_path / 'vehicle.csv', 0.2,
                           like) is None

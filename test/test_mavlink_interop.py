"""Test interop with MAVLink software that is not ours, from the package index.

MAVProxy as a router between mavlink_bridge and sim_vehicle, MAVSDK reading
sim_vehicle's attitude.
"""

import csv
import math
from pathlib import Path
import shutil
import sys
import time

from msg_adapters.ros import imu_to_attitude
from p15035_autopilot.runners.processes import Child
import pytest
from support.mavlink import bridge, free_udp_port, sim_vehicle, write_key
from support.mavlink_ros import Probe

# ros: starts rclpy nodes or DDS participants
pytestmark = pytest.mark.ros

DOMAIN_ID = 62
KEY = bytes(range(50, 82))


def test_bridge_and_sim_vehicle_through_mavproxy(tmp_path):
    pytest.importorskip('MAVProxy', reason='MAVProxy (requirements-test.txt) not installed')
    mavproxy = shutil.which('mavproxy.py', path=str(Path(sys.executable).parent))
    if mavproxy is None:
        pytest.skip('mavproxy.py not installed beside this python')
    a, b = free_udp_port(), free_udp_port()
    key = write_key(tmp_path / 'key', KEY)
    router = Child(
        [mavproxy, f'--master=udpin:127.0.0.1:{a}', f'--out=udpout:127.0.0.1:{b}',
         '--daemon', '--non-interactive', '--default-modules=', f'--state-basedir={tmp_path}'],
        name='mavproxy', log=tmp_path / 'mavproxy.log', cwd=tmp_path)
    vehicle = sim_vehicle(a, '--signing-key-file', str(key))
    link = bridge(b, DOMAIN_ID, 'output_mode:=do_set_actuator', f'signing_key_file:={key}')
    probe = Probe(DOMAIN_ID)
    try:
        assert probe.wait_subscribed(15.0), link.output()
        end = time.monotonic() + 20.0
        while time.monotonic() < end:
            probe.publish_elevons(5.0, -5.0)  # dD = +10 deg: roll right
            probe.spin(0.1)
            values = probe.last_diag()[2]
            if (len(probe.imus) > 15 and int(values.get('command_acks', 0)) > 5
                    and imu_to_attitude(probe.imus[-1][1])[0] > 1.0):
                break
        values = probe.last_diag()[2]
        assert values.get('link') == 'up', (values, link.output())
        assert int(values['command_acks']) > 5 and int(values['command_nacks']) == 0
        assert int(values['signed_accepted']) > 0 and values['signing'] == 'on'
        assert imu_to_attitude(probe.imus[-1][1])[0] > 1.0  # the plant rolled right
    finally:
        probe.close()
        codes = (link.stop(), vehicle.stop())
        router.stop(timeout_s=2.0)  # MAVProxy's exit code is not ours to check
    assert codes == (0, 0), (link.output(), vehicle.output())


def test_mavsdk_reads_sim_vehicle_attitude_in_agreement_with_the_plant(tmp_path):
    mavsdk = pytest.importorskip('mavsdk', reason='mavsdk 4.x (requirements-test.txt)')
    from mavsdk.plugins.telemetry import Telemetry
    port = free_udp_port()
    log = tmp_path / 'vehicle.csv'
    vehicle = sim_vehicle(port, '--x0', '10,0,0,0', '--log-csv', str(log), '--autopilot', 'px4')
    sdk = mavsdk.Mavsdk(mavsdk.Configuration.create_with_component_type(
        mavsdk.ComponentType.GROUND_STATION))
    got = []
    try:
        assert int(sdk.add_any_connection(f'udpin://127.0.0.1:{port}')) == 0
        system = sdk.first_autopilot(10.0)
        assert system is not None and system.get_system_id() == 1
        telemetry = Telemetry(system)
        telemetry.set_rate_attitude_euler(5.0)  # MAV_CMD_SET_MESSAGE_INTERVAL to the sim
        handle = telemetry.subscribe_attitude_euler(
            lambda e, _: got.append((e.roll_deg, e.pitch_deg, e.yaw_deg)))
        deadline = time.monotonic() + 10.0
        while len(got) < 15 and time.monotonic() < deadline:
            time.sleep(0.05)
        telemetry.unsubscribe_attitude_euler(handle)
    finally:
        sdk.destroy()
        assert vehicle.stop() == 0
    assert len(got) >= 15
    with open(log) as f:
        rows = [(float(r['phi_deg']), float(r['psi_deg'])) for r in csv.DictReader(f)]
    rows.append((10 * 0.177, 10 * -0.056))  # y(0) of x0, before the first logged step
    for roll, pitch, yaw in got:
        # Every MAVSDK sample is one of the plant's outputs (float32 on the wire).
        err = min(abs(roll - phi) + abs(math.remainder(yaw - psi, 360.0)) for phi, psi in rows)
        assert err < 1e-3 and pitch == 0.0, (roll, yaw)
    assert len({round(r, 4) for r, _, _ in got}) > 5  # it moved: not one frozen sample

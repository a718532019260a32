"""Test p15035_autopilot.mavlink.link: key files, link state, command freshness (no pymavlink)."""

import math

from p15035_autopilot.mavlink.link import (FreshCommand, LinkMonitor, load_signing_key,
                                           SigningKeyError, VehicleInfo)
import pytest
from support.files import write_key


def test_key_file_raw_and_hex_accepted(tmp_path):
    key = bytes(range(32))
    assert load_signing_key(str(write_key(tmp_path / 'raw', key))) == key
    hex_file = tmp_path / 'hex'
    hex_file.write_text(key.hex() + '\n')
    hex_file.chmod(0o400)
    assert load_signing_key(str(hex_file)) == key


@pytest.mark.parametrize('mode', [0o640, 0o604, 0o644, 0o660])
def test_key_file_readable_by_group_or_others_refused_without_leaking(tmp_path, mode):
    key = b'K' * 32
    path = write_key(tmp_path / 'key', key, mode)
    with pytest.raises(SigningKeyError) as info:
        load_signing_key(str(path))
    assert 'chmod 600' in str(info.value) and 'KKKK' not in str(info.value)


def test_key_file_wrong_size_missing_or_directory_refused(tmp_path):
    for path in (write_key(tmp_path / 'short', b'x' * 31), tmp_path / 'missing', tmp_path):
        with pytest.raises(SigningKeyError):
            load_signing_key(str(path))


def hb(sysid=1, compid=1, autopilot=3, vtype=1):
    return VehicleInfo(sysid, compid, autopilot, vtype)


def test_link_monitor_lock_on_loss_and_recovery_timing():
    link = LinkMonitor(timeout_s=1.5)
    assert link.state == 'waiting' and link.update(100.0) is None
    assert link.on_heartbeat(0.0, hb(autopilot=8, vtype=6)) is None  # a GCS is no vehicle
    assert link.on_heartbeat(0.0, hb(sysid=7, compid=1)) == 'up'
    assert link.vehicle.system_id == 7 and not link.accepts(1)
    assert link.on_heartbeat(1.0, hb(sysid=1)) is None  # other system ignored
    assert link.update(1.49) is None and link.up
    assert link.update(1.51) == 'lost' and not link.up and link.losses == 1
    assert link.update(9.0) is None
    assert link.on_heartbeat(10.0, hb(sysid=7)) == 'recovered' and link.recoveries == 1


def test_link_monitor_configured_system_id_only():
    link = LinkMonitor(timeout_s=1.0, vehicle_system_id=3)
    assert link.on_heartbeat(0.0, hb(sysid=1)) is None
    assert link.on_heartbeat(0.0, hb(sysid=3)) == 'up'
    with pytest.raises(ValueError):
        LinkMonitor(timeout_s=0.0)


def test_fresh_command_timeout_and_non_finite_refused():
    cmd = FreshCommand(timeout_s=0.5)
    assert not cmd.fresh(0.0)
    assert cmd.update(1.0, 2.0, -2.0) and cmd.fresh(1.5) and not cmd.fresh(1.51)
    assert not cmd.update(2.0, math.nan, 0.0) and cmd.left_deg == 2.0

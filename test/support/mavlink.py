"""Helpers for the MAVLink tests: free ports, child processes, a raw pymavlink peer."""

from __future__ import annotations

import os
from pathlib import Path
import socket
import sys
import time

os.environ.setdefault('MAVLINK20', '1')
from p15035_autopilot.runners.processes import Child, ros_environment  # noqa: E402
from pymavlink import mavutil  # noqa: E402
from pymavlink.dialects.v20 import common as mavlink  # noqa: E402

from .files import write_key  # noqa: E402, F401 (shared with the pure tests)

REPO = Path(__file__).resolve().parents[2]


def free_udp_port() -> int:
    """Return an ephemeral UDP port on 127.0.0.1 that was free a moment ago."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


def ros_env(domain_id: int) -> dict:
    """Environment of an isolated loopback graph, MAVLink 2."""
    return ros_environment(domain_id, MAVLINK20='1')


class Proc(Child):
    """A child process run from the repository, always stopped (SIGINT, SIGTERM, SIGKILL)."""

    def __init__(self, args: list[str], env: dict | None = None, name: str = '') -> None:
        super().__init__(args, name=name, env=env, cwd=REPO)


def sim_vehicle(port: int, *extra: str, url: str | None = None) -> Proc:
    """sim_vehicle sending to 127.0.0.1:port (udpout)."""
    return Proc([sys.executable, '-m', 'p15035_autopilot.cli.sim_vehicle',
                 '--url', url or f'udpout:127.0.0.1:{port}', *extra], name='sim_vehicle')


def bridge(port: int, domain_id: int, *params: str, url: str | None = None) -> Proc:
    """mavlink_bridge listening on 127.0.0.1:port (udpin), params as name:=value.

    No controller runs beside it here: commands are sent without one being active
    (``controller_node:=''``) unless the params say otherwise.
    """
    args = [sys.executable, '-m', 'p15035_autopilot.nodes.mavlink_bridge', '--ros-args',
            '-p', f'connection_url:={url or f"udpin:127.0.0.1:{port}"}',
            '-p', "controller_node:=''"]
    for p in params:
        args += ['-p', p]
    return Proc(args, env=ros_env(domain_id), name='mavlink_bridge')


def gcs(port: int, system_id: int = 255, component_id: int = 190, key: bytes | None = None):
    """Open a raw pymavlink peer listening on 127.0.0.1:port (what sim_vehicle sends to)."""
    conn = mavutil.mavlink_connection(f'udpin:127.0.0.1:{port}', source_system=system_id,
                                      source_component=component_id)
    if key is not None:
        conn.setup_signing(key, sign_outgoing=True,
                           allow_unsigned_callback=lambda *_: False)
    return conn


def wait_for(predicate, timeout_s: float, poll=None, period_s: float = 0.02):
    """Call ``poll`` until ``predicate()`` is truthy or the deadline passes."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if poll is not None:
            poll()
        else:
            time.sleep(period_s)
        value = predicate()
        if value:
            return value
    return predicate()


def raw_frame(msg, system_id: int = 1, component_id: int = 1, key: bytes | None = None,
              timestamp: int | None = None) -> bytes:
    """Bytes of one MAVLink 2 frame, optionally signed with ``key``."""
    mav = mavlink.MAVLink(None, srcSystem=system_id, srcComponent=component_id)
    if key is not None:
        mav.signing.secret_key = key
        mav.signing.sign_outgoing = True
        mav.signing.link_id = 7
        mav.signing.timestamp = timestamp if timestamp is not None else int(
            (time.time() - 1420070400) * 1e5)
    return bytes(msg.pack(mav))

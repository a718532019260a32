"""The MAVLink loop as four processes: sim_vehicle, mavlink_bridge, reference, controller.

sim_vehicle <-> MAVLink 2 (UDP 127.0.0.1, signed) <-> mavlink_bridge <-> ROS 2 (imu,
elevons) <-> controller (+ reference). This runner starts them, records the roll the
bridge publishes and the roll reference, stops everything with SIGINT and reports how
well the roll tracks the square wave (JSON on stdout, CSV in ``--out``)::

    python -m p15035_autopilot.cli.mavlink_demo --duration-s 45 --out out/mavlink

Signals: SIGINT and SIGTERM (whatever disposition was inherited) end the run early:
the four processes are stopped and reaped, the CSV and the report of what was
recorded are written, exit 0. The handlers are installed before anything else.
"""

from __future__ import annotations

import csv
import json
import math
import os
from pathlib import Path
import secrets
import socket
import sys
import time

from .processes import Children, ros_environment
from ..system.files import atomic_open, atomic_write
from ..system.stop import STOP

SETTLE_S = 2.5
"""Samples this soon after a reference edge are not counted as tracking [s]."""
START_TIMEOUT_S = 120.0
"""Longest wait for the first roll sample (the four processes' start-up) [s]."""


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


def _key_file(path: Path) -> Path:
    if not path.exists():
        fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        with os.fdopen(fd, 'wb') as f:
            f.write(secrets.token_bytes(32))
    return path


def commands(port: int, key: Path, out: Path, law: str, mode: str, reference: str,
             x0: str | None = None, vehicle: tuple = (), bridge: tuple = (),
             controller: tuple = ()) -> dict:
    """Return the four command lines (python -m: no install step needed).

    Each starts through :mod:`p15035_autopilot.cli.entry`, which installs the stop handlers
    before the heavy imports (a SIGINT during a child's start-up is not lost).
    ``vehicle`` adds sim_vehicle options, ``bridge`` and ``controller`` parameters
    (``name:=value``).
    """
    py = [sys.executable, '-m', 'p15035_autopilot.cli.entry']
    shape, amplitude, period = (reference.split(':') + ['10', '20'])[:3]
    return {
        'sim_vehicle': [*py, 'sim_vehicle',
                        '--url', f'udpout:127.0.0.1:{port}', '--signing-key-file', str(key),
                        '--log-csv', str(out / 'vehicle.csv')] + (['--x0', x0] if x0 else [])
        + list(vehicle),
        'mavlink_bridge': [*py, 'mavlink_bridge', '--ros-args',
                           '-p', f'connection_url:=udpin:127.0.0.1:{port}',
                           '-p', f'signing_key_file:={key}', '-p', f'output_mode:={mode}']
        + [a for p in bridge for a in ('-p', p)],
        'reference': [*py, 'reference', '--ros-args',
                      '-p', f'shape:={shape}', '-p', f'amplitude_deg:={float(amplitude)}',
                      '-p', f'period_s:={float(period)}'],
        'controller': [*py, 'controller', '--ros-args',
                       '-p', f'law:={law}', '-p', 'trigger:=imu', '-p', 'autostart:=true']
        + [a for p in controller for a in ('-p', p)],
    }


def tracking(rows: list[tuple[float, float, float]], settle_s: float = SETTLE_S) -> dict:
    """Tracking figures from (t [s], roll [deg], reference [deg]) samples."""
    last_edge, prev_ref, errors = -math.inf, None, []
    for t, roll, ref in rows:
        if prev_ref is not None and ref != prev_ref:
            last_edge = t
        prev_ref = ref
        if t - last_edge >= settle_s and last_edge > -math.inf:
            errors.append(roll - ref)
    edges = sum(1 for a, b in zip(rows, rows[1:]) if a[2] != b[2])
    tail = [abs(roll - ref) for t, roll, ref in rows if t >= rows[-1][0] - 2.0] if rows else []
    base = {'samples': len(rows), 'edges': edges, 'settled_samples': len(errors),
            'final_max_abs_error_deg': max(tail) if tail else None}
    if not errors:
        return base
    return {**base,
            'rms_error_deg': math.sqrt(sum(e * e for e in errors) / len(errors)),
            'max_abs_error_deg': max(abs(e) for e in errors)}


def run(duration_s: float, out: Path, law: str = 'mrsmc', mode: str = 'rc_override',
        reference: str = 'square:10:20', domain_id: int | None = None,
        x0: str | None = None, vehicle: tuple = (), bridge: tuple = (),
        controller: tuple = ()) -> dict:
    """Start the four processes, record roll and reference, stop them; the report.

    ``vehicle``, ``bridge``, ``controller``: extra options of the command lines (see
    :func:`commands`; the JSBSim flight of :mod:`~p15035_autopilot.runners.mavlink_flight`).

    ``duration_s`` [s] of the loop are recorded, counted from the first roll sample
    (with a reference): the start-up of the four processes (imports, discovery, the
    MAVLink link; several seconds on a loaded machine) does not shorten the record. No
    sample within ``START_TIMEOUT_S``: RuntimeError.
    """
    import rclpy
    from rclpy.context import Context
    from sensor_msgs.msg import Imu
    from std_msgs.msg import Float64

    from msg_adapters.ros import imu_to_attitude

    out.mkdir(parents=True, exist_ok=True)
    key = _key_file(out / 'signing.key')
    # Not the default domain 0 unless asked: stay off other ROS graphs.
    env = ros_environment(domain_id if domain_id is not None
                          else int(os.environ.get('ROS_DOMAIN_ID', '43')))
    os.environ.update({k: env[k] for k in ('ROS_AUTOMATIC_DISCOVERY_RANGE',)})
    context = Context()
    rclpy.init(context=context, domain_id=int(env.get('ROS_DOMAIN_ID', '0')))
    node = rclpy.create_node('mavlink_demo_recorder', context=context)
    executor = rclpy.executors.SingleThreadedExecutor(context=context)
    executor.add_node(node)
    state = {'ref': None}
    rows: list[tuple[float, float, float]] = []
    t0 = time.monotonic()

    def on_ref(msg: Float64) -> None:
        state['ref'] = math.degrees(msg.data)

    def on_imu(msg: Imu) -> None:
        if state['ref'] is not None:
            rows.append((time.monotonic() - t0, imu_to_attitude(msg)[0], state['ref']))

    from rclpy.qos import qos_profile_sensor_data
    node.create_subscription(Float64, 'roll_reference', on_ref, 10)
    node.create_subscription(Imu, 'imu', on_imu, qos_profile_sensor_data)
    procs = Children()
    try:
        lines = commands(_free_port(), key, out, law, mode, reference, x0, vehicle, bridge,
                         controller)
        for name, cmd in lines.items():
            procs.start(name, cmd, out, env=env)
        start_deadline = time.monotonic() + START_TIMEOUT_S
        while not STOP:
            now = time.monotonic()
            if rows and now - t0 >= rows[0][0] + duration_s:
                break
            if not rows and now > start_deadline:
                raise RuntimeError(f'no roll sample within {START_TIMEOUT_S:g} s; see '
                                   f'{out}/<name>.log')
            executor.spin_once(timeout_sec=0.05)
            dead = procs.dead()
            if dead:
                raise RuntimeError(f'{dead} exited early; see {out}/<name>.log')
    finally:
        codes = procs.stop()
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=context)
    with atomic_open(out / 'tracking.csv', 'w', newline='') as f:
        w = csv.writer(f)
        w.writerow(['t_s', 'roll_deg', 'roll_reference_deg'])
        w.writerows(rows)
    report = {'law': law, 'output_mode': mode, 'reference': reference,
              'duration_s': duration_s, 'exit_codes': codes,
              'start_up_s': round(rows[0][0], 3) if rows else None, **tracking(rows)}
    if STOP:
        report['stopped_after_s'] = round(time.monotonic() - t0, 3)
    atomic_write(out / 'report.json', json.dumps(report, indent=2) + '\n')
    return report


def write_report(out: Path, report: dict) -> Path:
    """Write ``out/report.json`` (a temporary name renamed when complete)."""
    path = out / 'report.json'
    atomic_write(path, json.dumps(report, indent=2) + '\n')
    return path


def exit_now(status: int) -> None:
    """Flush stdout and stderr and end the process (every file is closed by now).

    Skips the interpreter's teardown of rclpy, numpy, scipy... (0.1-2 s on a loaded
    machine), so that a stop on SIGINT or SIGTERM ends within its 2 s.
    """
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(status)

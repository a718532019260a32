"""Flight-log readers for identification: MCAP (this package), PX4 ULog, ArduPilot DataFlash.

Each reader returns ``(t_att, phi_deg, psi_deg, t_u, dD_deg)``: attitude samples (roll,
and heading psi clockwise from north, as the paper's model and JSBSim use) and surface
samples (dD = dL - dR, positive trailing edge down), with times in seconds. Frames:

- MCAP: sensor_msgs/Imu orientation is FLU in ENU (REP 103); converted with
  :func:`msg_adapters.ros.quaternion_to_attitude`. Elevons from sensor_msgs/JointState
  ``elevons`` (radians, names left_elevon/right_elevon). Times are header stamps.
- PX4 ULog (pyulog): ``vehicle_attitude.q`` is the FRD-to-NED quaternion (w, x, y, z).
  Surfaces from ``actuator_servos.control[i]`` (normalised -1..1) or, in older logs,
  ``actuator_outputs.output[i]`` (PWM microseconds, 1500 centre, +-500 full travel).
- ArduPilot DataFlash (pymavlink DFReader): ``ATT.Roll``, ``ATT.Yaw`` [deg] (NED) and
  ``RCOU.C<n>`` (PWM microseconds). Times from ``TimeUS``.

Normalised or PWM outputs become degrees with ``range_deg`` (deflection at full travel).
Servo reversal and trim are the airframe's: check the sign of dD against a known roll.

Vehicle and channel roles are checked from what the log says about itself, and a log of
another vehicle is refused by name: ULog parameters ``MAV_TYPE`` (1: fixed wing) and
``CA_AIRFRAME`` (1: fixed wing), ``vehicle_status.vehicle_type`` (2: fixed wing), and the
chosen servos' ``CA_SV_CS<i>_TYPE`` (5/6: left/right elevon) or the PWM outputs'
``PWM_MAIN_FUNC<n>`` (101-112: a motor); DataFlash ``MSG`` firmware text (ArduCopter,
Rover, ...) and ``SERVO<n>_FUNCTION`` (77/78: left/right elevon, 33-40: a motor). A log
that says nothing about them is read as before.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from p15035_autopilot.study.identify import FlightLog, LogError, read_csv_log, resample

PWM_CENTRE_US = 1500.0
PWM_HALF_RANGE_US = 500.0


class FlightLogError(ValueError):
    """A log is malformed or lacks the channels identification needs."""


MAV_TYPES = {0: 'generic', 1: 'fixed wing', 2: 'quadrotor', 3: 'coaxial helicopter',
             4: 'helicopter', 10: 'ground rover', 12: 'submarine', 13: 'hexarotor',
             14: 'octorotor', 15: 'tricopter', 19: 'VTOL tailsitter duorotor',
             20: 'VTOL tailsitter quadrotor', 21: 'VTOL tiltrotor', 22: 'VTOL fixed rotor'}
FIXED_WING_MAV_TYPES = (1, 19, 20, 21, 22)
PX4_AIRFRAMES = {0: 'multirotor', 1: 'fixed wing', 2: 'standard VTOL', 3: 'tiltrotor VTOL',
                 4: 'tailsitter VTOL', 5: 'rover (Ackermann)', 6: 'rover (differential)',
                 7: 'motors only', 8: 'multirotor with tilt', 9: 'custom',
                 10: 'helicopter (tail ESC)', 11: 'helicopter (tail servo)',
                 12: 'helicopter (coaxial)'}
FIXED_WING_AIRFRAMES = (1, 2, 3, 4)
PX4_SURFACES = {0: 'empty', 1: 'left aileron', 2: 'right aileron', 3: 'elevator',
                4: 'rudder', 5: 'left elevon', 6: 'right elevon', 7: 'left V-tail',
                8: 'right V-tail', 9: 'left flap', 10: 'right flap', 11: 'airbrake',
                12: 'custom', 13: 'left A-tail', 14: 'right A-tail',
                15: 'single-channel aileron', 16: 'steering wheel', 17: 'left spoiler',
                18: 'right spoiler'}
ARDUPILOT_FUNCTIONS = {0: 'disabled', 1: 'RC passthrough', 4: 'aileron', 19: 'elevator',
                       21: 'rudder', 70: 'throttle', 77: 'left elevon', 78: 'right elevon',
                       **{32 + k: f'motor {k}' for k in range(1, 9)}}


def _px4_checks(path: Path, params: dict, vehicle_type, left: int, right: int,
                pwm: bool) -> None:
    """Refuse a PX4 log of another vehicle or with other roles on the chosen outputs."""
    mav = params.get('MAV_TYPE')
    if mav is not None and int(mav) not in FIXED_WING_MAV_TYPES:
        raise FlightLogError(f'{path}: vehicle MAV_TYPE {int(mav)} '
                             f'({MAV_TYPES.get(int(mav), "unknown")}), not a fixed wing: its '
                             'outputs are no elevons')
    frame = params.get('CA_AIRFRAME')
    if frame is not None and int(frame) not in FIXED_WING_AIRFRAMES:
        raise FlightLogError(f'{path}: CA_AIRFRAME {int(frame)} '
                             f'({PX4_AIRFRAMES.get(int(frame), "unknown")}), not a fixed wing')
    if vehicle_type is not None and int(vehicle_type) not in (2,):
        name = {1: 'rotary wing', 3: 'rover', 4: 'airship'}.get(int(vehicle_type), 'unknown')
        raise FlightLogError(f'{path}: vehicle_status.vehicle_type {int(vehicle_type)} '
                             f'({name}), not a fixed wing')
    for channel, want in ((left, 5), (right, 6)):
        if pwm:
            function = params.get(f'PWM_MAIN_FUNC{channel}')
            if function is not None and 101 <= int(function) <= 112:
                raise FlightLogError(f'{path}: output {channel} is motor {int(function) - 100} '
                                     f'(PWM_MAIN_FUNC{channel} = {int(function)}), not an '
                                     'elevon: choose --elevon-channels')
            continue
        kind = params.get(f'CA_SV_CS{channel - 1}_TYPE')
        if kind is not None and int(kind) != want:
            raise FlightLogError(
                f'{path}: servo {channel} is a {PX4_SURFACES.get(int(kind), "unknown")} '
                f'(CA_SV_CS{channel - 1}_TYPE = {int(kind)}), not the '
                f'{PX4_SURFACES[want]}: choose --elevon-channels')


def _ardupilot_checks(path: Path, params: dict, firmware: str, left: int,
                      right: int) -> None:
    """Refuse a DataFlash log of another vehicle or with other roles on the chosen outputs."""
    for other in ('ArduCopter', 'Rover', 'ArduSub', 'AntennaTracker', 'Blimp'):
        if other.lower() in firmware.lower():
            raise FlightLogError(f'{path}: firmware {firmware.strip()!r}: not a fixed wing')
    for channel, want in ((left, 77), (right, 78)):
        function = params.get(f'SERVO{channel}_FUNCTION')
        if function is not None and int(function) != want:
            raise FlightLogError(
                f'{path}: output {channel} is {ARDUPILOT_FUNCTIONS.get(int(function), "function")}'
                f' (SERVO{channel}_FUNCTION = {int(function)}), not the '
                f'{ARDUPILOT_FUNCTIONS[want]}: choose --elevon-channels')


def _check_channels(channels) -> tuple[int, int]:
    left, right = (int(c) for c in channels)
    if left < 1 or right < 1 or left == right:
        raise FlightLogError(f'elevon channels must be two different numbers >= 1, got '
                             f'{channels}')
    return left, right


def ned_quaternion_to_roll_yaw(q_wxyz: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Roll and yaw [deg] (ZYX Euler, NED/FRD) of quaternions (N, 4) ordered w, x, y, z."""
    q = np.asarray(q_wxyz, dtype=float)
    w, x, y, z = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return np.degrees(roll), np.degrees(yaw)


def read_ulog(path: Path, channels=(1, 2), range_deg: float = 25.0):
    """Read a PX4 ULog (see the module notes)."""
    try:
        from pyulog import ULog
    except ImportError:  # pragma: no cover - pinned in requirements.txt
        raise FlightLogError('reading ULog needs pyulog (pip install pyulog)') from None
    left, right = _check_channels(channels)
    try:
        ulog = ULog(str(path), ['vehicle_attitude', 'actuator_servos', 'actuator_outputs',
                                'vehicle_status'])
    except Exception as exc:  # pyulog raises bare exceptions on corrupt files
        raise FlightLogError(f'{path}: not a readable ULog ({exc})') from None
    data = {d.name: d.data for d in ulog.data_list if d.multi_id == 0}
    status = data.get('vehicle_status', {})
    vehicle_type = (status['vehicle_type'][-1] if 'vehicle_type' in status
                    and len(status['vehicle_type']) else None)
    _px4_checks(path, dict(ulog.initial_parameters), vehicle_type, left, right,
                pwm='actuator_servos' not in data)
    if 'vehicle_attitude' not in data:
        raise FlightLogError(f'{path}: ULog lacks vehicle_attitude')
    att = data['vehicle_attitude']
    try:
        q = np.column_stack([att[f'q[{i}]'] for i in range(4)])
    except KeyError:
        raise FlightLogError(f'{path}: vehicle_attitude lacks q[0..3]') from None
    roll, yaw = ned_quaternion_to_roll_yaw(q)
    t_att = att['timestamp'] * 1e-6
    if 'actuator_servos' in data:
        srv = data['actuator_servos']
        try:
            lo, ro = srv[f'control[{left - 1}]'], srv[f'control[{right - 1}]']
        except KeyError:
            raise FlightLogError(f'{path}: actuator_servos lacks control[{left - 1}] or '
                                 f'control[{right - 1}]') from None
        dD = (lo - ro) * range_deg
        t_u = srv['timestamp'] * 1e-6
    elif 'actuator_outputs' in data:
        out = data['actuator_outputs']
        try:
            lo, ro = out[f'output[{left - 1}]'], out[f'output[{right - 1}]']
        except KeyError:
            raise FlightLogError(f'{path}: actuator_outputs lacks output[{left - 1}] or '
                                 f'output[{right - 1}]') from None
        dD = (lo - ro) / PWM_HALF_RANGE_US * range_deg
        t_u = out['timestamp'] * 1e-6
    else:
        raise FlightLogError(f'{path}: ULog lacks actuator_servos and actuator_outputs')
    return t_att, roll, yaw, t_u, dD


def read_dataflash(path: Path, channels=(1, 2), range_deg: float = 25.0):
    """Read an ArduPilot DataFlash .bin log (see the module notes)."""
    from pymavlink import DFReader
    left, right = _check_channels(channels)
    try:
        log = DFReader.DFReader_binary(str(path), zero_time_base=True)
    except Exception as exc:  # DFReader raises bare exceptions on corrupt files
        raise FlightLogError(f'{path}: not a readable DataFlash log ({exc})') from None
    att, rcou, params, firmware = [], [], {}, ''
    cl, cr = f'C{left}', f'C{right}'
    while True:
        try:
            m = log.recv_match(type=['ATT', 'RCOU', 'PARM', 'MSG'])
        except Exception as exc:
            raise FlightLogError(f'{path}: corrupt DataFlash record ({exc})') from None
        if m is None:
            break
        if m.get_type() == 'PARM':
            params[str(m.Name)] = m.Value
        elif m.get_type() == 'MSG':
            if not firmware and str(m.Message).startswith(('Ardu', 'Rover', 'Blimp')):
                firmware = str(m.Message)
        elif m.get_type() == 'ATT':
            att.append((m.TimeUS * 1e-6, m.Roll, m.Yaw))
        else:
            try:
                rcou.append((m.TimeUS * 1e-6, getattr(m, cl), getattr(m, cr)))
            except AttributeError:
                raise FlightLogError(f'{path}: RCOU lacks {cl} or {cr}') from None
    _ardupilot_checks(path, params, firmware, left, right)
    if not att:
        raise FlightLogError(f'{path}: DataFlash log lacks ATT')
    if not rcou:
        raise FlightLogError(f'{path}: DataFlash log lacks RCOU')
    a, r = np.array(att, dtype=float), np.array(rcou, dtype=float)
    dD = (r[:, 1] - r[:, 2]) / PWM_HALF_RANGE_US * range_deg
    return a[:, 0], a[:, 1], a[:, 2], r[:, 0], dD


def read_mcap(path: Path, imu_topic: str = '/imu', elevons_topic: str = '/elevons'):
    """Read this package's MCAP recording (see the module notes)."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    from .ros import ELEVON_NAMES, quaternion_to_attitude
    att, surf = [], []
    try:
        with open(path, 'rb') as f:
            reader = make_reader(f, decoder_factories=[DecoderFactory()])
            for _schema, channel, message, msg in reader.iter_decoded_messages(
                    topics=[imu_topic, elevons_topic]):
                stamp = msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec
                t = stamp if stamp > 0 else message.log_time * 1e-9
                if channel.topic == imu_topic:
                    o = msg.orientation
                    att.append((t,) + quaternion_to_attitude((o.x, o.y, o.z, o.w)))
                else:
                    names = list(msg.name)
                    if not all(n in names for n in ELEVON_NAMES):
                        raise FlightLogError(f'{path}: {elevons_topic} lacks {ELEVON_NAMES}')
                    pos = [msg.position[names.index(n)] for n in ELEVON_NAMES]
                    surf.append((t, math.degrees(pos[0] - pos[1])))
    except FlightLogError:
        raise
    except Exception as exc:  # the mcap reader raises its own types on corrupt files
        raise FlightLogError(f'{path}: not a readable MCAP recording ({exc})') from None
    if not att:
        raise FlightLogError(f'{path}: MCAP has no {imu_topic} (sensor_msgs/Imu) messages')
    if not surf:
        raise FlightLogError(f'{path}: MCAP has no {elevons_topic} (JointState) messages')
    a, s = np.array(att), np.array(surf)
    return a[:, 0], a[:, 1], a[:, 2], s[:, 0], s[:, 1]


def load_log(path: Path, rate_hz: float = 5.0, **options) -> FlightLog:
    """Read an identification log by its extension, resampled to ``rate_hz``.

    .csv (this package), .mcap, .ulg (PX4), .bin/.log (ArduPilot DataFlash).
    """
    if not path.is_file():
        raise LogError(f'log file {path} does not exist')
    suffix = path.suffix.lower()
    if suffix == '.csv':
        log = read_csv_log(path)
        if len(log.t) > 1 and not np.allclose(np.diff(log.t), 1.0 / rate_hz, rtol=1e-3):
            return resample(log.t, log.phi, log.psi, log.t, log.u, rate_hz, log.source)
        return log
    readers = {'.mcap': read_mcap, '.ulg': read_ulog, '.bin': read_dataflash,
               '.log': read_dataflash}
    if suffix not in readers:
        raise LogError(f'{path}: unknown log type {suffix!r}; use .csv, .mcap, .ulg or .bin')
    try:
        t_att, phi, psi, t_u, u = readers[suffix](path, **options)
    except FlightLogError as exc:
        raise LogError(str(exc)) from None
    return resample(t_att, phi, psi, t_u, u, rate_hz, str(path))

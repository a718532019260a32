"""Write small flight logs in the PX4 ULog and ArduPilot DataFlash binary formats.

Written from the formats' public specifications (ULog: header, 'B' flag bits, 'F' formats,
'A' subscriptions, 'D' data; DataFlash: 0xA3 0x95 headers, FMT records describing the
others) so that the readers are tested on files they did not write themselves.
"""

import math
import struct

import numpy as np


def ned_quaternion(roll_deg, pitch_deg, yaw_deg):
    """FRD-to-NED quaternion (w, x, y, z) of ZYX Euler angles [deg]."""
    r, p, y = (math.radians(v) / 2 for v in (roll_deg, pitch_deg, yaw_deg))
    cr, sr, cp, sp, cy, sy = (math.cos(r), math.sin(r), math.cos(p), math.sin(p),
                              math.cos(y), math.sin(y))
    return (cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy)


def _ulog_msg(kind, payload):
    return struct.pack('<HB', len(payload), ord(kind)) + payload


def _ulog_param(name, value):
    """Return a ULog 'P' (parameter) message: int32 for ints, float otherwise."""
    if isinstance(value, int):
        key, data = f'int32_t {name}', struct.pack('<i', value)
    else:
        key, data = f'float {name}', struct.pack('<f', value)
    return _ulog_msg('P', bytes([len(key)]) + key.encode() + data)


def write_ulog(path, t_s, roll_deg, yaw_deg, left_norm, right_norm, servos=True, params=None):
    """Write vehicle_attitude and actuator_servos (or actuator_outputs PWM) to a ULog.

    ``params``: parameters of the log's definitions section (e.g. ``{'MAV_TYPE': 2}``).
    """
    out = bytearray(b'ULog\x01\x12\x35' + bytes([1]) + struct.pack('<Q', 0))
    out += _ulog_msg('B', bytes(16) + struct.pack('<3Q', 0, 0, 0))
    for name, value in (params or {}).items():
        out += _ulog_param(name, value)
    out += _ulog_msg('F', b'vehicle_attitude:uint64_t timestamp;float[4] q;')
    if servos:
        out += _ulog_msg('F', b'actuator_servos:uint64_t timestamp;uint64_t timestamp_sample;'
                              b'float[8] control;')
        name = b'actuator_servos'
    else:
        out += _ulog_msg('F', b'actuator_outputs:uint64_t timestamp;uint32_t noutputs;'
                              b'float[16] output;')
        name = b'actuator_outputs'
    out += _ulog_msg('A', struct.pack('<BH', 0, 0) + b'vehicle_attitude')
    out += _ulog_msg('A', struct.pack('<BH', 0, 1) + name)
    for t, r, y, lo, ro in zip(t_s, roll_deg, yaw_deg, left_norm, right_norm):
        us = int(round(t * 1e6))
        q = ned_quaternion(r, 2.0, y)
        out += _ulog_msg('D', struct.pack('<HQ4f', 0, us, *q))
        if servos:
            ctrl = [lo, ro] + [0.0] * 6
            out += _ulog_msg('D', struct.pack('<HQQ8f', 1, us + 1000, us, *ctrl))
        else:
            pwm = [1500 + 500 * lo, 1500 + 500 * ro] + [1500.0] * 14
            out += _ulog_msg('D', struct.pack('<HQI16f', 1, us + 1000, 16, *pwm))
    path.write_bytes(bytes(out))
    return path


_DF_TYPES = {'Q': 'Q', 'f': 'f', 'H': 'H', 'B': 'B', 'n': '4s', 'N': '16s', 'Z': '64s'}


def _df_fmt(msg_type, name, fmt, columns):
    length = 3 + struct.calcsize('<' + ''.join(_DF_TYPES[c] for c in fmt))
    return (b'\xa3\x95\x80' + struct.pack('<BB4s16s64s', msg_type, length, name.encode(),
                                          fmt.encode(), columns.encode()))


def write_dataflash(path, t_s, roll_deg, yaw_deg, left_pwm, right_pwm, params=None,
                    firmware=''):
    """Write ATT and RCOU records to a DataFlash .bin log (and PARM, MSG records)."""
    out = bytearray()
    out += _df_fmt(128, 'FMT', 'BBnNZ', 'Type,Length,Name,Format,Columns')
    out += _df_fmt(129, 'ATT', 'Qffffff', 'TimeUS,DesRoll,Roll,DesPitch,Pitch,DesYaw,Yaw')
    out += _df_fmt(130, 'RCOU', 'QHHHH', 'TimeUS,C1,C2,C3,C4')
    out += _df_fmt(131, 'PARM', 'QNf', 'TimeUS,Name,Value')
    out += _df_fmt(132, 'MSG', 'QZ', 'TimeUS,Message')
    if firmware:
        out += b'\xa3\x95' + struct.pack('<BQ64s', 132, 1, firmware.encode())
    for name, value in (params or {}).items():
        out += b'\xa3\x95' + struct.pack('<BQ16sf', 131, 2, name.encode(), float(value))
    for t, r, y, lo, ro in zip(t_s, roll_deg, yaw_deg, left_pwm, right_pwm):
        us = int(round(t * 1e6)) + 1_000_000
        out += b'\xa3\x95' + struct.pack('<BQffffff', 129, us, r, r, 2.0, 2.0, y % 360, y % 360)
        out += b'\xa3\x95' + struct.pack('<BQHHHH', 130, us + 1000, int(round(lo)),
                                         int(round(ro)), 1500, 1500)
    path.write_bytes(bytes(out))
    return path


def paper_form_log(steps=900, seed=3, tau=0.2, amplitude=3.0):
    """Return (t, phi, psi, u, den, num) of a known paper-form model driven by a PRBS."""
    p0 = 0.999
    den = np.polymul([1, -p0], np.polymul([1, -0.95], [1, -0.8, 0.3]))
    num = np.zeros((2, 5))
    num[0, 1:3] = 0.2 * np.array([1, -p0])
    num[1, 1:3] = [-0.02, 0.04]
    rng = np.random.default_rng(seed)
    u = amplitude * np.sign(rng.standard_normal(steps))
    from scipy.signal import lfilter
    phi = lfilter(num[0], den, u)
    psi = lfilter(num[1], den, u)
    return np.arange(steps) * tau, phi, psi, u, den, num

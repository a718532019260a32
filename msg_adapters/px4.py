"""PX4's ROS 2 messages (px4_msgs over uXRCE-DDS) <-> the package's ENU/FLU topics.

The only place that converts PX4's NED/FRD attitude to ROS's ENU/FLU (REP 103) for the
px4_bridge node, and the elevon deflections to PX4's normalised servo setpoints:

- VehicleAttitude.q is the Hamilton quaternion (w, x, y, z) of the FRD body in the NED
  earth frame; the Imu orientation is FLU in ENU (x, y, z, w):
  ``q_ENU_FLU = q_ENU_NED * q_NED_FRD * q_FRD_FLU`` with the two fixed half-turns
  ``q_ENU_NED`` (pi about (1, 1, 0)/sqrt 2: x and y swap, z flips) and ``q_FRD_FLU``
  (pi about x). Roll keeps its sign (right wing down positive in both), FLU pitch is
  minus FRD pitch, ENU yaw is pi/2 minus NED yaw (:mod:`msg_adapters.ros`).
- ActuatorServos.control: ``deflection / elevon_limit`` in [-1, 1] on the left and right
  elevon outputs (PX4's CA_SV_CS* order on the vehicle: ``left_servo`` and
  ``right_servo``); every other output NaN (PX4: not driven, disarmed value).
- OffboardControlMode: ``direct_actuator`` only, sent at ``OFFBOARD_RATE_HZ`` (PX4 needs
  more than 2 Hz, and fails safe after ``OFFBOARD_TIMEOUT_S`` without it: COM_OF_LOSS_T).
- Timestamps: PX4 fields are microseconds; the bridge gives its clock in microseconds
  (the PX4 ROS 2 examples' habit; the uXRCE-DDS agent's time sync maps them).

Without the built messages (``make interfaces``) the classes are None and
:data:`MISSING` says why.
"""

from __future__ import annotations

import math
from typing import Sequence

from .ros import attitude_to_imu, ns_to_stamp

try:
    from px4_msgs.msg import ActuatorServos, OffboardControlMode, VehicleAttitude
    MISSING = ''
except ImportError as exc:  # not built (no cmake, or make interfaces not run)
    ActuatorServos = OffboardControlMode = VehicleAttitude = None
    MISSING = f'px4_msgs not importable ({exc}); run make interfaces'

OFFBOARD_RATE_HZ = 10.0
"""Rate of the OffboardControlMode heartbeat [Hz] (PX4 requires > 2 Hz)."""

OFFBOARD_TIMEOUT_S = 0.5
"""PX4's offboard loss timeout (COM_OF_LOSS_T default) [s]: no heartbeat this long ->
failsafe."""

NUM_SERVOS = 8
"""Length of ActuatorServos.control (its NUM_CONTROLS)."""

_H = math.sqrt(0.5)
Q_ENU_NED = (0.0, _H, _H, 0.0)
"""(w, x, y, z) of the rotation taking NED vectors to ENU."""
Q_FRD_FLU = (0.0, 1.0, 0.0, 0.0)
"""(w, x, y, z) of the rotation taking FLU vectors to FRD (its own inverse up to sign)."""


def _mul(a: Sequence[float], b: Sequence[float]) -> tuple[float, float, float, float]:
    """Hamilton product a * b of quaternions (w, x, y, z)."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw)


def _conj(q: Sequence[float]) -> tuple[float, float, float, float]:
    return q[0], -q[1], -q[2], -q[3]


def ned_frd_to_enu_flu(q_wxyz: Sequence[float]) -> tuple[float, float, float, float]:
    """FLU-in-ENU quaternion (w, x, y, z) of a FRD-in-NED one (PX4's VehicleAttitude.q)."""
    return _mul(_mul(Q_ENU_NED, q_wxyz), Q_FRD_FLU)


def enu_flu_to_ned_frd(q_wxyz: Sequence[float]) -> tuple[float, float, float, float]:
    """Inverse of :func:`ned_frd_to_enu_flu`."""
    return _mul(_mul(_conj(Q_ENU_NED), q_wxyz), _conj(Q_FRD_FLU))


def euler_to_ned_quaternion(roll_rad: float, pitch_rad: float, yaw_rad: float
                            ) -> tuple[float, float, float, float]:
    """(w, x, y, z) FRD-in-NED of aerospace Z-Y-X Euler angles (PX4's Eulerf -> Quatf)."""
    cr, sr = math.cos(0.5 * roll_rad), math.sin(0.5 * roll_rad)
    cp, sp = math.cos(0.5 * pitch_rad), math.sin(0.5 * pitch_rad)
    cy, sy = math.cos(0.5 * yaw_rad), math.sin(0.5 * yaw_rad)
    return (cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy)


def vehicle_attitude_to_imu(msg, stamp_ns: int, imu=None):
    """sensor_msgs/Imu (orientation only, FLU in ENU) of a px4_msgs/VehicleAttitude.

    ``stamp_ns``: the Imu stamp (the bridge's clock at the sample). ``imu``: an Imu made
    here earlier, refilled. The quaternion is passed on as it is (not normalised): the
    controller judges it (its norm check names a corrupt sample).
    """
    if imu is None:
        imu = attitude_to_imu(0.0, 0.0, stamp_ns)
    w, x, y, z = ned_frd_to_enu_flu([float(v) for v in msg.q])
    o = imu.orientation
    o.x, o.y, o.z, o.w = x, y, z, w
    ns_to_stamp(stamp_ns, imu.header.stamp)
    return imu


def attitude_to_vehicle_attitude(roll_deg: float, pitch_deg: float, heading_deg: float,
                                 timestamp_us: int, msg=None):
    """px4_msgs/VehicleAttitude of NED/FRD roll, pitch and heading (NED yaw) [deg]."""
    msg = VehicleAttitude() if msg is None else msg
    msg.timestamp = msg.timestamp_sample = int(timestamp_us)
    msg.q = [float(v) for v in euler_to_ned_quaternion(
        math.radians(roll_deg), math.radians(pitch_deg), math.radians(heading_deg))]
    return msg


def servo_setpoints(left_deg: float, right_deg: float, elevon_limit_deg: float,
                    timestamp_us: int, left_servo: int = 0, right_servo: int = 1, msg=None):
    """px4_msgs/ActuatorServos: each elevon ``deflection / elevon_limit_deg`` in [-1, 1].

    The other outputs are NaN (not driven). Raises ValueError on a non-finite
    deflection (never sent: NaN would disarm that surface).
    """
    if not (math.isfinite(left_deg) and math.isfinite(right_deg)):
        raise ValueError(f'refusing a non-finite elevon command ({left_deg}, {right_deg})')
    control = [math.nan] * NUM_SERVOS
    control[left_servo] = max(-1.0, min(1.0, left_deg / elevon_limit_deg))
    control[right_servo] = max(-1.0, min(1.0, right_deg / elevon_limit_deg))
    msg = ActuatorServos() if msg is None else msg
    msg.timestamp = msg.timestamp_sample = int(timestamp_us)
    msg.control = control
    return msg


def servo_deflections(msg, elevon_limit_deg: float, left_servo: int = 0,
                      right_servo: int = 1) -> tuple[float, float]:
    """(left, right) elevon deflections [deg] of an ActuatorServos (the vehicle's side)."""
    control = list(msg.control)
    return (float(control[left_servo]) * elevon_limit_deg,
            float(control[right_servo]) * elevon_limit_deg)


def offboard_heartbeat(timestamp_us: int, msg=None):
    """px4_msgs/OffboardControlMode asking for direct actuator control only."""
    msg = OffboardControlMode() if msg is None else msg
    msg.timestamp = int(timestamp_us)
    msg.position = msg.velocity = msg.acceleration = False
    msg.attitude = msg.body_rate = msg.thrust_and_torque = False
    msg.direct_actuator = True
    return msg

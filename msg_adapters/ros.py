"""ROS 2 message adapters: the model's degrees <-> radians and ENU/FLU on topics.

Conventions (REP 103), fixed here once for every node:

- Roll: the model's phi [deg] is the FLU body roll about the forward axis,
  ``phi_deg = degrees(roll_FLU)``. Positive roll is right wing down, the same sign
  as NED/FRD roll, so roll keeps its sign between ROS and MAVLink.
- Yaw: the model's psi [deg] is a *heading deviation*, clockwise seen from above,
  from a heading origin. Positive dD rolls right and the aircraft turns right
  (clockwise), so psi grows while the ENU yaw (counter-clockwise from east)
  *decreases*::

      yaw_ENU = yaw_origin_rad - radians(psi_deg)
      psi_deg = degrees(wrap(yaw_origin_rad - yaw_ENU))

  With the default origin ``pi/2`` (ENU yaw of north) psi is the compass
  heading, i.e. the NED yaw: ``yaw_NED = radians(psi_deg)`` and
  ``yaw_ENU = pi/2 - yaw_NED``.
- Elevons: positive deflection is trailing edge down; JointState positions and
  the ``elevon_difference`` topic carry radians; dD = dL - dR.
- Time stamps: builtin_interfaces/Time <-> integer nanoseconds, so that a
  stamp survives the round trip exactly (the lockstep loop matches on it). A Time
  is valid when ``0 <= sec <= 2**31 - 1`` and ``0 <= nanosec < 1e9``; every stamp
  made here is valid, and :func:`check_stamp` refuses an incoming one that is not,
  or that is zero, far in the future or going backwards.
- Incoming attitudes: a quaternion is judged by its direction (normalised with a
  scaled norm, so components near the float limits do not overflow), and refused
  when it is non-finite, zero, or when its norm is further than
  ``QUATERNION_NORM_TOLERANCE`` from 1 (a corrupt sample, not a rotation).
"""

from __future__ import annotations

import math
from typing import Iterable, Sequence

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Vector3Stamped
import numpy as np
from p15035_autopilot.model.angles import unwrap_deg, wrap_180, wrap_pi  # noqa: F401 (re-exported)
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import Float64

DEFAULT_YAW_ORIGIN_RAD = math.pi / 2
"""ENU yaw of psi = 0: north, so that psi is the compass heading (NED yaw)."""

ELEVON_NAMES = ('left_elevon', 'right_elevon')
"""JointState names of the two surfaces, left first."""

QUATERNION_MIN_NORM = 1e-6
"""A quaternion shorter than this cannot be normalised."""

QUATERNION_NORM_TOLERANCE = 0.1
"""An incoming quaternion's norm must be within 1 +- this (REP 103: unit quaternions)."""

STAMP_SEC_MAX = 2**31 - 1
"""Largest ``sec`` of a builtin_interfaces/Time (int32)."""

STAMP_NS_MAX = STAMP_SEC_MAX * 1_000_000_000 + 999_999_999
"""Largest stamp [ns] a builtin_interfaces/Time can carry."""

STAMP_MAX_AHEAD_S = 1.0
"""An incoming stamp further ahead of the receiver's clock than this is refused [s]."""

STAMP_MAX_BEHIND_S = 60.0
"""An incoming stamp further behind the receiver's clock than this is refused [s]."""

REFERENCE_MAX_ABS_RAD = 1e6
"""A reference [rad] larger than this in magnitude is refused as corrupt (not a limit)."""


class InvalidAttitude(ValueError):
    """An Imu orientation that gives no usable roll and yaw."""


class InvalidStamp(ValueError):
    """A header stamp that is not a valid, plausible time for the receiver."""


class InvalidReference(ValueError):
    """A reference value that is not finite or not plausible."""


class InvalidCommand(ValueError):
    """A JointState that gives no usable left and right elevon deflection."""


def stamp_to_ns(stamp: Time) -> int:
    """builtin_interfaces/Time as integer nanoseconds (not checked: see check_stamp)."""
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def ns_to_stamp(ns: int, into: Time | None = None) -> Time:
    """Integer nanoseconds in [0, STAMP_NS_MAX] as builtin_interfaces/Time.

    ``into``: a Time to refill in place (a reused message's stamp).

    Raises
    ------
    ValueError
        ``ns`` is negative or beyond the int32 seconds of a Time (it would wrap).
    """
    if not 0 <= ns <= STAMP_NS_MAX:
        raise ValueError(f'stamp 0 <= ns <= {STAMP_NS_MAX} failed (ns = {ns})')
    sec, nanosec = divmod(int(ns), 1_000_000_000)
    if into is None:
        return Time(sec=sec, nanosec=nanosec)
    into.sec, into.nanosec = sec, nanosec
    return into


def valid_stamp_ns(ns: int, fallback_ns: int) -> int:
    """``ns`` if a Time can carry it, else ``fallback_ns`` clipped into the valid range.

    For outgoing stamps: whatever the inputs, a published stamp is a valid Time.
    """
    if 0 <= ns <= STAMP_NS_MAX:
        return ns
    return min(max(int(fallback_ns), 0), STAMP_NS_MAX)


def check_stamp(stamp: Time, now_ns: int, last_ns: int | None = None, *,
                clock_known: bool = True, max_ahead_s: float = STAMP_MAX_AHEAD_S,
                max_behind_s: float = STAMP_MAX_BEHIND_S) -> int:
    """Integer nanoseconds of an incoming stamp, after checking it is usable.

    Parameters
    ----------
    stamp : builtin_interfaces/Time
        The header stamp received.
    now_ns : int
        The receiver's clock [ns] (sim time under ``use_sim_time``).
    last_ns : int or None
        The last stamp accepted from this input [ns]; a stamp before it is refused
        (equal is accepted: a repeated sample). None: no order check.
    clock_known : bool
        False while the receiver's clock has no time yet (sim time before the first
        ``/clock``): the future and past checks are skipped.
    max_ahead_s, max_behind_s : float
        Window around ``now_ns`` the stamp must lie in [s].

    Raises
    ------
    InvalidStamp
        Naming the failed condition: sec >= 0, nanosec < 1e9, not zero (an unset
        header), not far in the future or the past, not going backwards.
    """
    sec, nanosec = int(stamp.sec), int(stamp.nanosec)
    if sec < 0:
        raise InvalidStamp(f'stamp sec >= 0 failed (sec = {sec})')
    if not 0 <= nanosec < 1_000_000_000:
        raise InvalidStamp(f'stamp 0 <= nanosec < 1e9 failed (nanosec = {nanosec})')
    if sec > STAMP_SEC_MAX:
        raise InvalidStamp(f'stamp sec <= {STAMP_SEC_MAX} failed (sec = {sec})')
    ns = sec * 1_000_000_000 + nanosec
    if clock_known:
        if ns == 0 and now_ns > max_behind_s * 1e9:
            raise InvalidStamp('stamp is zero (header stamp not set)')
        if ns > now_ns + max_ahead_s * 1e9:
            raise InvalidStamp(f'stamp {(ns - now_ns) * 1e-9:.3g} s ahead of the clock '
                               f'(max {max_ahead_s} s)')
        if ns < now_ns - max_behind_s * 1e9:
            raise InvalidStamp(f'stamp {(now_ns - ns) * 1e-9:.3g} s behind the clock '
                               f'(max {max_behind_s} s)')
    if last_ns is not None and ns < last_ns:
        raise InvalidStamp(f'stamp going backwards ({(last_ns - ns) * 1e-9:.3g} s before '
                           'the last one)')
    return ns


# --- attitude ---------------------------------------------------------------------------

def psi_deg_to_enu_yaw(psi_deg: float, yaw_origin_rad: float = DEFAULT_YAW_ORIGIN_RAD) -> float:
    """ENU yaw [rad, wrapped] of the model's heading deviation psi [deg]."""
    return wrap_pi(yaw_origin_rad - math.radians(psi_deg))


def enu_yaw_to_psi_deg(yaw_rad: float, yaw_origin_rad: float = DEFAULT_YAW_ORIGIN_RAD) -> float:
    """Model heading deviation psi [deg, wrapped to [-180, 180)] of an ENU yaw [rad]."""
    return wrap_180(math.degrees(yaw_origin_rad - yaw_rad))


def _euler_zyx_to_quaternion(yaw_rad: float, pitch_rad: float, roll_rad: float
                             ) -> tuple[float, float, float, float]:
    """(x, y, z, w) of the intrinsic Z-Y-X rotation yaw, pitch, roll [rad].

    The product qz(yaw) qy(pitch) qx(roll) written out; equal to scipy's
    ``Rotation.from_euler('ZYX', [yaw, pitch, roll]).as_quat()`` (the tests check it),
    at a tenth of the cost per message.
    """
    cy, sy = math.cos(0.5 * yaw_rad), math.sin(0.5 * yaw_rad)
    cp, sp = math.cos(0.5 * pitch_rad), math.sin(0.5 * pitch_rad)
    cr, sr = math.cos(0.5 * roll_rad), math.sin(0.5 * roll_rad)
    return (sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy)


def _quaternion_to_euler_zyx(x: float, y: float, z: float, w: float
                             ) -> tuple[float, float, float]:
    """(yaw, pitch, roll) [rad] of a unit quaternion, intrinsic Z-Y-X.

    Equal to scipy's ``Rotation.from_quat(q).as_euler('ZYX')`` away from gimbal lock
    (pitch = +-90 deg, where roll and yaw are not defined; far outside any flight
    envelope the controller accepts).
    """
    roll = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2.0 * (w * y - z * x))))
    yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return yaw, pitch, roll


def attitude_to_quaternion(roll_deg: float, psi_deg: float, pitch_deg: float = 0.0,
                           yaw_origin_rad: float = DEFAULT_YAW_ORIGIN_RAD) -> np.ndarray:
    """FLU-in-ENU quaternion (x, y, z, w) of model roll phi and heading psi [deg].

    Pitch [deg] is positive nose down in FLU (rotation about +y, the left wing).
    """
    return np.array(_attitude_quaternion(roll_deg, psi_deg, pitch_deg, yaw_origin_rad))


def _attitude_quaternion(roll_deg: float, psi_deg: float, pitch_deg: float,
                         yaw_origin_rad: float) -> tuple[float, float, float, float]:
    if not (math.isfinite(roll_deg) and math.isfinite(psi_deg) and math.isfinite(pitch_deg)):
        raise InvalidAttitude('attitude must be finite, got roll, psi, pitch = '
                              f'{(roll_deg, psi_deg, pitch_deg)}')
    return _euler_zyx_to_quaternion(psi_deg_to_enu_yaw(psi_deg, yaw_origin_rad),
                                    math.radians(pitch_deg), math.radians(roll_deg))


def quaternion_to_attitude(xyzw: Sequence[float],
                           yaw_origin_rad: float = DEFAULT_YAW_ORIGIN_RAD,
                           norm_tolerance: float | None = QUATERNION_NORM_TOLERANCE
                           ) -> tuple[float, float]:
    """Model (roll phi, heading psi) [deg] of a FLU-in-ENU quaternion (x, y, z, w).

    Raises
    ------
    InvalidAttitude
        The quaternion has a non-finite component, is too short to normalise or
        its norm is not within 1 +- ``norm_tolerance`` (see normalised_quaternion).
    """
    q = np.asarray(xyzw, dtype=float)
    if q.shape != (4,):
        raise InvalidAttitude(f'quaternion must have 4 finite components, got {q.tolist()}')
    return _attitude(*(float(v) for v in q), yaw_origin_rad, norm_tolerance)


def normalised_quaternion(x: float, y: float, z: float, w: float,
                          norm_tolerance: float | None = QUATERNION_NORM_TOLERANCE
                          ) -> tuple[float, float, float, float]:
    """Return the unit quaternion (x, y, z, w) of the same direction (scaled norm).

    The components are divided by the largest magnitude before squaring, so a
    finite quaternion never overflows (or underflows) to a wrong direction:
    (1e308, 0, 0, 0) is (1, 0, 0, 0), a 180 deg roll.

    Parameters
    ----------
    x, y, z, w : float
        The quaternion's components (any scale).
    norm_tolerance : float or None
        Refuse a norm further than this from 1; None accepts any norm above
        ``QUATERNION_MIN_NORM`` (direction only).

    Raises
    ------
    InvalidAttitude
        A component is not finite, the norm is below ``QUATERNION_MIN_NORM``, or
        it is further than ``norm_tolerance`` from 1.
    """
    if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(z) and math.isfinite(w)):
        raise InvalidAttitude(f'quaternion must have 4 finite components, got {[x, y, z, w]}')
    scale = max(abs(x), abs(y), abs(z), abs(w))
    if scale == 0.0:
        raise InvalidAttitude('quaternion cannot be normalised (norm = 0)')
    sx, sy, sz, sw = x / scale, y / scale, z / scale, w / scale
    scaled_norm = math.sqrt(sx * sx + sy * sy + sz * sz + sw * sw)  # in [1, 2]
    norm = scale * scaled_norm  # may be inf for huge components: only compared
    if norm < QUATERNION_MIN_NORM:
        raise InvalidAttitude(f'quaternion cannot be normalised (norm = {norm:.3g})')
    if norm_tolerance is not None and not abs(norm - 1.0) <= norm_tolerance:
        raise InvalidAttitude(f'quaternion norm {norm:.6g} not within 1 +- {norm_tolerance} '
                              '(not a unit quaternion)')
    return sx / scaled_norm, sy / scaled_norm, sz / scaled_norm, sw / scaled_norm


def _attitude(x: float, y: float, z: float, w: float, yaw_origin_rad: float,
              norm_tolerance: float | None = QUATERNION_NORM_TOLERANCE
              ) -> tuple[float, float]:
    yaw, _pitch, roll = _quaternion_to_euler_zyx(
        *normalised_quaternion(x, y, z, w, norm_tolerance))
    return math.degrees(roll), enu_yaw_to_psi_deg(yaw, yaw_origin_rad)


def imu_to_attitude(msg: Imu, yaw_origin_rad: float = DEFAULT_YAW_ORIGIN_RAD
                    ) -> tuple[float, float]:
    """Model (roll phi, heading psi) [deg] from sensor_msgs/Imu orientation.

    Raises
    ------
    InvalidAttitude
        As :func:`quaternion_to_attitude` (the norm within 1 +- 0.1).
    """
    o = msg.orientation
    return _attitude(o.x, o.y, o.z, o.w, yaw_origin_rad)


def attitude_to_imu(roll_deg: float, psi_deg: float, stamp_ns: int, frame_id: str = 'base_link',
                    yaw_origin_rad: float = DEFAULT_YAW_ORIGIN_RAD, msg: Imu | None = None) -> Imu:
    """sensor_msgs/Imu carrying only the orientation (rates and accelerations unknown).

    Per the Imu message definition, element 0 of a covariance set to -1 marks the
    angular velocity and the linear acceleration as not provided. ``msg``: an Imu
    made by this function earlier, refilled (a publisher's message reused per sample).
    """
    if msg is None:
        msg = Imu()
        msg.header.frame_id = frame_id
        msg.angular_velocity_covariance[0] = -1.0
        msg.linear_acceleration_covariance[0] = -1.0
    q = _attitude_quaternion(roll_deg, psi_deg, 0.0, yaw_origin_rad)
    ns_to_stamp(stamp_ns, msg.header.stamp)
    o = msg.orientation
    o.x, o.y, o.z, o.w = q
    return msg


# --- scalars and elevons ----------------------------------------------------------------

def deg_to_float64(value_deg: float) -> Float64:
    """std_msgs/Float64 in radians of a value in degrees."""
    if not math.isfinite(value_deg):
        raise ValueError(f'refusing to publish a non-finite value ({value_deg})')
    return Float64(data=math.radians(value_deg))


def float64_to_deg(msg: Float64) -> float:
    """Degrees of a std_msgs/Float64 in radians (may be non-finite: check it)."""
    return math.degrees(msg.data)


def stamped_scalar(value: float, stamp_ns: int,
                   msg: Vector3Stamped | None = None) -> Vector3Stamped:
    """geometry_msgs/Vector3Stamped carrying one scalar in ``vector.x`` (y = z = 0).

    ROS 2 has no stamped Float64 among its standard messages (std_msgs/Float64 itself
    is marked deprecated); a stamp lets plots line the scalar up with the imu it
    answers. ``msg``: one made by this function earlier, refilled in place.
    """
    if not math.isfinite(value):
        raise ValueError(f'refusing to publish a non-finite value ({value})')
    if msg is None:
        msg = Vector3Stamped()
    ns_to_stamp(stamp_ns, msg.header.stamp)
    msg.vector.x = float(value)
    return msg


def deg_to_stamped_rad(value_deg: float, stamp_ns: int,
                       msg: Vector3Stamped | None = None) -> Vector3Stamped:
    """:func:`stamped_scalar` in radians of a value in degrees."""
    return stamped_scalar(math.radians(value_deg) if math.isfinite(value_deg) else value_deg,
                          stamp_ns, msg)


def stamped_scalar_value(msg: Vector3Stamped) -> float:
    """Return the scalar of a :func:`stamped_scalar` message (``vector.x``)."""
    return msg.vector.x


def reference_rad(msg: Float64) -> float:
    """Return the value [rad] of a reference message, checked finite and plausible.

    Raises
    ------
    InvalidReference
        The value is not finite or its magnitude exceeds ``REFERENCE_MAX_ABS_RAD``
        (corrupt: limits such as max_roll_reference_deg are the receiver's check).
    """
    value = float(msg.data)
    if not math.isfinite(value):
        raise InvalidReference(f'reference is not finite ({value})')
    if abs(value) > REFERENCE_MAX_ABS_RAD:
        raise InvalidReference(f'|reference| <= {REFERENCE_MAX_ABS_RAD:g} rad failed '
                               f'({value:.6g})')
    return value


def elevons_to_joint_state(left_deg: float, right_deg: float, stamp_ns: int,
                           msg: JointState | None = None) -> JointState:
    """sensor_msgs/JointState with the left and right elevon positions [rad].

    ``msg``: a JointState made by this function earlier, refilled in place.
    """
    if not (math.isfinite(left_deg) and math.isfinite(right_deg)):
        raise InvalidCommand(f'refusing a non-finite elevon command ({left_deg}, {right_deg})')
    if msg is None:
        msg = JointState()
        msg.name = list(ELEVON_NAMES)
    ns_to_stamp(stamp_ns, msg.header.stamp)
    msg.position = [math.radians(left_deg), math.radians(right_deg)]
    return msg


def joint_state_to_elevons(msg: JointState) -> tuple[float, float]:
    """(left, right) deflections [deg] from a JointState, matched by name.

    Raises
    ------
    InvalidCommand
        A surface is missing or its position is not finite.
    """
    names = list(msg.name)
    positions = list(msg.position)
    out = []
    for name in ELEVON_NAMES:
        if name not in names or names.index(name) >= len(positions):
            raise InvalidCommand(f'JointState has no position for {name!r}')
        value = positions[names.index(name)]
        if not math.isfinite(value):
            raise InvalidCommand(f'{name} position is not finite ({value})')
        out.append(math.degrees(value))
    return out[0], out[1]


# --- diagnostics ------------------------------------------------------------------------

LEVELS = {'OK': DiagnosticStatus.OK, 'WARN': DiagnosticStatus.WARN,
          'ERROR': DiagnosticStatus.ERROR, 'STALE': DiagnosticStatus.STALE}


def diagnostic_array(stamp_ns: int, name: str, hardware_id: str, level: str, message: str,
                     values: Iterable[tuple[str, object]]) -> DiagnosticArray:
    """diagnostic_msgs/DiagnosticArray with one status; values are stringified."""
    status = DiagnosticStatus(level=LEVELS[level], name=name, message=message,
                              hardware_id=hardware_id)
    status.values = [KeyValue(key=str(k), value=str(v)) for k, v in values]
    array = DiagnosticArray()
    array.header.stamp = ns_to_stamp(stamp_ns)
    array.status = [status]
    return array


def diagnostic_values(array: DiagnosticArray) -> dict[str, str]:
    """Key/value pairs of the first status of a DiagnosticArray."""
    return {kv.key: kv.value for kv in array.status[0].values} if array.status else {}

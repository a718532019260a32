"""MAVLink <-> model conversions: frames, units, output encodings.

The only place that converts MAVLink's NED/FRD attitude to ROS's ENU/FLU, and elevon
deflections [deg] to what each autopilot output mode carries:

``rc_override``
    RC_CHANNELS_OVERRIDE (70): the roll channel carries dD = dL - dR, the pitch
    channel dA = (dL + dR)/2, as PWM with min/trim/max and a deflection at full stick.
``do_set_actuator``
    MAV_CMD_DO_SET_ACTUATOR (187): left/right normalised to -1..1 in an actuator set.
``actuator_control_target``
    SET_ACTUATOR_CONTROL_TARGET (139): left/right normalised in a control group.
``servo``
    MAV_CMD_DO_SET_SERVO (183): one PWM per output.

Every encoder has an inverse decoder, used by ``sim_vehicle`` and the tests. Frames:
roll keeps its sign, FLU pitch = -FRD pitch, ENU yaw = pi/2 - NED yaw, body rates
FRD (p, q, r) -> FLU (p, -q, -r).
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
import os

import numpy as np

os.environ.setdefault('MAVLINK20', '1')
from pymavlink.dialects.v20 import common as mavlink  # noqa: E402, I100
from p15035_autopilot.params.tables import OUTPUT_MODES, output_parameters  # noqa: E402, I100
from scipy.spatial.transform import Rotation  # noqa: E402, I100


RC_IGNORE = 65535
"""RC_CHANNELS_OVERRIDE: UINT16_MAX ignores a channel (ch1-18)."""
RC_RELEASE_LOW = 0
"""RC_CHANNELS_OVERRIDE: 0 releases ch1-8 back to the RC radio."""
RC_RELEASE_HIGH = 65534
"""RC_CHANNELS_OVERRIDE: UINT16_MAX - 1 releases ch9-18 (0 means ignore there)."""
RC_CHANNELS = 18

MAX_RATE_RAD_S = 35.0
"""Body rates beyond this [rad/s] (2000 deg/s, a gyro's full scale) are implausible."""

# NED -> ENU (swap x/y, negate z) and FLU -> FRD (negate y, z); both proper rotations.
_ENU_FROM_NED = Rotation.from_matrix([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
_FRD_FROM_FLU = Rotation.from_matrix(np.diag([1.0, -1.0, -1.0]))


# ----------------------------------------------------------------------------- attitude
def attitude_problem(roll_rad: float, pitch_rad: float, yaw_rad: float,
                     rates_rad_s: tuple[float, float, float]) -> str | None:
    """Why an ATTITUDE sample must be dropped, or None when it is usable.

    Roll in [-pi, pi], pitch in [-pi/2, pi/2], yaw in [-2 pi, 2 pi] (some autopilots
    send 0..2 pi), rates finite and below :data:`MAX_RATE_RAD_S`.
    """
    values = (roll_rad, pitch_rad, yaw_rad, *rates_rad_s)
    if not all(isinstance(v, (int, float)) and math.isfinite(v) for v in values):
        return 'non-finite field'
    tol = 1e-6
    if abs(roll_rad) > math.pi + tol:
        return f'roll {roll_rad:.3f} rad out of [-pi, pi]'
    if abs(pitch_rad) > math.pi / 2 + tol:
        return f'pitch {pitch_rad:.3f} rad out of [-pi/2, pi/2]'
    if abs(yaw_rad) > 2 * math.pi + tol:
        return f'yaw {yaw_rad:.3f} rad out of [-2 pi, 2 pi]'
    if max(abs(r) for r in rates_rad_s) > MAX_RATE_RAD_S:
        return f'body rate above {MAX_RATE_RAD_S} rad/s'
    return None


def ned_frd_to_enu_flu(roll_rad: float, pitch_rad: float, yaw_rad: float) -> Rotation:
    """Orientation of FLU body axes in ENU from NED/FRD Euler angles (ZYX, MAVLink)."""
    r_ned_frd = Rotation.from_euler('ZYX', [yaw_rad, pitch_rad, roll_rad])
    return _ENU_FROM_NED * r_ned_frd * _FRD_FROM_FLU


def enu_flu_to_ned_frd(orientation: Rotation) -> tuple[float, float, float]:
    """Inverse of :func:`ned_frd_to_enu_flu`: (roll, pitch, yaw) NED/FRD [rad]."""
    r_ned_frd = _ENU_FROM_NED.inv() * orientation * _FRD_FROM_FLU.inv()
    yaw, pitch, roll = r_ned_frd.as_euler('ZYX')
    return float(roll), float(pitch), float(yaw)


def frd_to_flu_rates(p: float, q: float, r: float) -> tuple[float, float, float]:
    """Body rates FRD -> FLU [rad/s]: (p, -q, -r)."""
    return float(p), -float(q), -float(r)


def imu_from_attitude(msg, stamp):
    """sensor_msgs/Imu (ENU/FLU) from a MAVLink ATTITUDE, or None if it is unusable.

    Parameters
    ----------
    msg : MAVLink_attitude_message
        ATTITUDE: roll, pitch, yaw [rad] and rollspeed, pitchspeed, yawspeed [rad/s].
    stamp : builtin_interfaces/Time
        Receive time to stamp the message with.
    """
    from sensor_msgs.msg import Imu  # ROS types only when a ROS node asks for them

    rates = (msg.rollspeed, msg.pitchspeed, msg.yawspeed)
    if attitude_problem(msg.roll, msg.pitch, msg.yaw, rates) is not None:
        return None
    x, y, z, w = ned_frd_to_enu_flu(msg.roll, msg.pitch, msg.yaw).as_quat()
    out = Imu()
    out.header.stamp = stamp
    out.header.frame_id = 'base_link'
    out.orientation.x, out.orientation.y = float(x), float(y)
    out.orientation.z, out.orientation.w = float(z), float(w)
    p, q, r = frd_to_flu_rates(*rates)
    out.angular_velocity.x, out.angular_velocity.y, out.angular_velocity.z = p, q, r
    out.linear_acceleration_covariance[0] = -1.0  # not provided (REP 145)
    return out


# ----------------------------------------------------------------------------- outputs
@dataclass(frozen=True)
class PwmRange:
    """PWM end points of one output [us]; trim is the neutral pulse."""

    min_us: int = 1000
    trim_us: int = 1500
    max_us: int = 2000

    def __post_init__(self) -> None:
        if not 500 <= self.min_us < self.trim_us < self.max_us <= 2500:
            raise ValueError(f'500 <= pwm min < trim < max <= 2500 failed '
                             f'({self.min_us}, {self.trim_us}, {self.max_us})')

    def encode(self, unit: float) -> int:
        """PWM [us] for a normalised value in -1..1 (clamped), piecewise linear."""
        u = min(max(unit, -1.0), 1.0)
        span = (self.max_us - self.trim_us) if u >= 0 else (self.trim_us - self.min_us)
        return int(round(self.trim_us + u * span))

    def decode(self, pwm_us: float) -> float:
        """Normalised value -1..1 for a PWM [us] (clamped to the range)."""
        pwm = min(max(pwm_us, self.min_us), self.max_us)
        if pwm >= self.trim_us:
            return (pwm - self.trim_us) / (self.max_us - self.trim_us)
        return (pwm - self.trim_us) / (self.trim_us - self.min_us)


@dataclass(frozen=True)
class Channel:
    """Sign, trim and scale of one output.

    Parameters
    ----------
    full_scale_deg : float
        Deflection [deg] at normalised +1 (full stick, maximum PWM).
    reversed : bool
        Output moves the other way (normalised value negated).
    trim_deg : float
        Deflection [deg] the output makes at normalised 0; compensated.
    pwm : PwmRange
        PWM end points (rc_override and servo modes).
    """

    full_scale_deg: float = 25.0
    reversed: bool = False  # noqa: A003 - the autopilot term
    trim_deg: float = 0.0
    pwm: PwmRange = field(default_factory=PwmRange)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.full_scale_deg) and self.full_scale_deg > 0):
            raise ValueError(f'full_scale_deg > 0 failed ({self.full_scale_deg})')
        if not (math.isfinite(self.trim_deg) and abs(self.trim_deg) < self.full_scale_deg):
            raise ValueError(f'|trim_deg| < full_scale_deg failed ({self.trim_deg})')

    @property
    def sign(self) -> float:
        return -1.0 if self.reversed else 1.0

    def to_unit(self, deg: float) -> float:
        """Normalised output -1..1 (clamped) for a deflection [deg]."""
        u = self.sign * (deg - self.trim_deg) / self.full_scale_deg
        return min(max(u, -1.0), 1.0)

    def from_unit(self, unit: float) -> float:
        """Deflection [deg] for a normalised output."""
        return self.sign * unit * self.full_scale_deg + self.trim_deg

    def to_pwm(self, deg: float) -> int:
        return self.pwm.encode(self.to_unit(deg))

    def from_pwm(self, pwm_us: float) -> float:
        return self.from_unit(self.pwm.decode(pwm_us))


def _default_pitch() -> Channel:
    # ArduPilot convention: pitch stick back (nose up, trailing edges up, dA < 0)
    # gives the higher PWM, so dA > 0 maps to low PWM.
    return Channel(25.0, reversed=True)


@dataclass(frozen=True)
class OutputConfig:
    """How elevon deflections map onto the autopilot's outputs, per output mode.

    Parameters
    ----------
    mode : str
        One of :data:`OUTPUT_MODES`.
    left, right : Channel
        The surfaces, for do_set_actuator, actuator_control_target and servo.
    roll, pitch : Channel
        rc_override sticks: roll carries dD (full_scale_deg = dD at full stick),
        pitch carries dA.
    roll_channel, pitch_channel : int
        RC channel numbers (1..18).
    actuator_set : int
        DO_SET_ACTUATOR set index (param7); 0 addresses "Actuator Set 1..6".
    left_actuator, right_actuator : int
        Actuator numbers 1..6 within the set.
    control_group : int
        SET_ACTUATOR_CONTROL_TARGET group_mlx.
    left_control, right_control : int
        Control indices 0..7 in the group.
    left_servo, right_servo : int
        DO_SET_SERVO output numbers (SERVOn).
    limit_deg : float
        Surface deflection limit [deg], applied before encoding.
    """

    mode: str = 'rc_override'
    left: Channel = field(default_factory=Channel)
    right: Channel = field(default_factory=Channel)
    roll: Channel = field(default_factory=lambda: Channel(50.0))
    pitch: Channel = field(default_factory=_default_pitch)
    roll_channel: int = 1
    pitch_channel: int = 2
    actuator_set: int = 0
    left_actuator: int = 1
    right_actuator: int = 2
    control_group: int = 0
    left_control: int = 0
    right_control: int = 1
    left_servo: int = 1
    right_servo: int = 2
    limit_deg: float = 25.0

    def __post_init__(self) -> None:
        if self.mode not in OUTPUT_MODES:
            raise ValueError(f'output_mode {self.mode!r} is not one of {OUTPUT_MODES}')
        checks = (
            (1 <= self.roll_channel <= RC_CHANNELS and 1 <= self.pitch_channel <= RC_CHANNELS
             and self.roll_channel != self.pitch_channel, 'rc channels in 1..18 and distinct'),
            (0 <= self.actuator_set <= 255, 'actuator_set in 0..255'),
            (1 <= self.left_actuator <= 6 and 1 <= self.right_actuator <= 6
             and self.left_actuator != self.right_actuator, 'actuators in 1..6 and distinct'),
            (0 <= self.control_group <= 255, 'control_group in 0..255'),
            (0 <= self.left_control <= 7 and 0 <= self.right_control <= 7
             and self.left_control != self.right_control, 'controls in 0..7 and distinct'),
            (1 <= self.left_servo <= 32 and 1 <= self.right_servo <= 32
             and self.left_servo != self.right_servo, 'servo outputs in 1..32 and distinct'),
            (math.isfinite(self.limit_deg) and self.limit_deg > 0, 'limit_deg > 0'),
        )
        for ok, what in checks:
            if not ok:
                raise ValueError(f'output config: {what} failed')

    def clamp(self, deg: float) -> float:
        """Deflection limited to +-limit_deg."""
        return min(max(deg, -self.limit_deg), self.limit_deg)


@dataclass(frozen=True)
class Surfaces:
    """A decoded surface command [deg]; None where the frame leaves a surface alone."""

    left_deg: float | None = None
    right_deg: float | None = None
    released: bool = False


def encode(cfg: OutputConfig, left_deg: float, right_deg: float,
           target_system: int, target_component: int,
           time_usec: int = 0) -> list:
    """Build the MAVLink messages that command the elevons to (left_deg, right_deg).

    Deflections are clamped to ``cfg.limit_deg`` first. Positive = trailing edge down.
    """
    if not (math.isfinite(left_deg) and math.isfinite(right_deg)):
        raise ValueError('elevon deflections must be finite')
    dl, dr = cfg.clamp(left_deg), cfg.clamp(right_deg)
    if cfg.mode == 'rc_override':
        chans = [RC_IGNORE] * RC_CHANNELS
        chans[cfg.roll_channel - 1] = cfg.roll.to_pwm(dl - dr)
        chans[cfg.pitch_channel - 1] = cfg.pitch.to_pwm(0.5 * (dl + dr))
        return [mavlink.MAVLink_rc_channels_override_message(
            target_system, target_component, *chans)]
    if cfg.mode == 'do_set_actuator':
        params = [math.nan] * 6  # NaN: leave that actuator unchanged
        params[cfg.left_actuator - 1] = cfg.left.to_unit(dl)
        params[cfg.right_actuator - 1] = cfg.right.to_unit(dr)
        return [mavlink.MAVLink_command_long_message(
            target_system, target_component, mavlink.MAV_CMD_DO_SET_ACTUATOR, 0,
            *params, float(cfg.actuator_set))]
    if cfg.mode == 'actuator_control_target':
        controls = [0.0] * 8
        controls[cfg.left_control] = cfg.left.to_unit(dl)
        controls[cfg.right_control] = cfg.right.to_unit(dr)
        return [mavlink.MAVLink_set_actuator_control_target_message(
            time_usec, cfg.control_group, target_system, target_component, controls)]
    return [mavlink.MAVLink_command_long_message(
        target_system, target_component, mavlink.MAV_CMD_DO_SET_SERVO, 0,
        float(servo), float(ch.to_pwm(d)), 0, 0, 0, 0, 0)
        for servo, ch, d in ((cfg.left_servo, cfg.left, dl), (cfg.right_servo, cfg.right, dr))]


def rc_release(cfg: OutputConfig, target_system: int, target_component: int):
    """RC_CHANNELS_OVERRIDE that hands the driven channels back to the RC radio."""
    chans = [RC_IGNORE] * RC_CHANNELS
    for ch in (cfg.roll_channel, cfg.pitch_channel):
        chans[ch - 1] = RC_RELEASE_LOW if ch <= 8 else RC_RELEASE_HIGH
    return mavlink.MAVLink_rc_channels_override_message(target_system, target_component, *chans)


def _rc_value(msg, ch: int) -> int:
    return int(getattr(msg, f'chan{ch}_raw'))


def decode(cfg: OutputConfig, msg) -> Surfaces | None:
    """Surface command carried by one received MAVLink message (None: not a command).

    Inverse of :func:`encode` for all four modes, whatever ``cfg.mode`` is, with the
    same channel mapping. rc_override: ignore values leave the stick as is; release
    values return ``released=True`` (the vehicle goes back to its RC radio).
    """
    kind = msg.get_type()
    if kind == 'RC_CHANNELS_OVERRIDE':
        roll, pitch = _rc_value(msg, cfg.roll_channel), _rc_value(msg, cfg.pitch_channel)

        def released(ch: int, v: int) -> bool:
            return v == (RC_RELEASE_LOW if ch <= 8 else RC_RELEASE_HIGH)

        def ignored(ch: int, v: int) -> bool:
            return v == RC_IGNORE or (ch > 8 and v == 0)

        if released(cfg.roll_channel, roll) or released(cfg.pitch_channel, pitch):
            return Surfaces(released=True)
        if ignored(cfg.roll_channel, roll) or ignored(cfg.pitch_channel, pitch):
            return None
        dD, dA = cfg.roll.from_pwm(roll), cfg.pitch.from_pwm(pitch)
        return Surfaces(dA + 0.5 * dD, dA - 0.5 * dD)
    if kind == 'COMMAND_LONG' and msg.command == mavlink.MAV_CMD_DO_SET_ACTUATOR:
        if msg.param7 != cfg.actuator_set:  # NaN or another set
            return None
        params = (msg.param1, msg.param2, msg.param3, msg.param4, msg.param5, msg.param6)
        left, right = params[cfg.left_actuator - 1], params[cfg.right_actuator - 1]
        return Surfaces(_unit_to_deg(cfg.left, left), _unit_to_deg(cfg.right, right))
    if kind == 'SET_ACTUATOR_CONTROL_TARGET':
        if msg.group_mlx != cfg.control_group:
            return None
        return Surfaces(_unit_to_deg(cfg.left, msg.controls[cfg.left_control]),
                        _unit_to_deg(cfg.right, msg.controls[cfg.right_control]))
    if kind == 'COMMAND_LONG' and msg.command == mavlink.MAV_CMD_DO_SET_SERVO:
        servo, pwm = msg.param1, msg.param2
        if not (math.isfinite(servo) and math.isfinite(pwm) and 500 <= pwm <= 2500):
            return None
        servo = int(round(servo))
        if servo == cfg.left_servo:
            return Surfaces(left_deg=cfg.left.from_pwm(pwm))
        if servo == cfg.right_servo:
            return Surfaces(right_deg=cfg.right.from_pwm(pwm))
    return None


def _unit_to_deg(ch: Channel, unit: float) -> float | None:
    """Deflection for a normalised value; None for NaN (no change) or out of -1..1."""
    if not (math.isfinite(unit) and -1.0 - 1e-6 <= unit <= 1.0 + 1e-6):
        return None
    return ch.from_unit(unit)


# ----------------------------------------------------------------------------- connection
def connect(url: str, *, source_system: int, source_component: int, baud: int = 57600):
    """Open a MAVLink 2 connection with pymavlink.

    Parameters
    ----------
    url : str
        ``udpin:HOST:PORT``, ``udpout:HOST:PORT``, ``tcp:HOST:PORT``, ``tcpin:HOST:PORT``
        or ``serial:DEVICE[:BAUD]`` (a bare device path works too).
    source_system, source_component : int
        Our MAVLink ids.
    baud : int
        Serial baud rate when the URL does not give one.
    """
    from pymavlink import mavutil

    if url.startswith('serial:'):
        device, _, rate = url[len('serial:'):].partition(':')
        if rate:
            try:
                baud = int(rate)
            except ValueError:
                raise ValueError(f'bad baud rate in {url!r}') from None
        url = device
    elif not url.startswith(('udpin:', 'udpout:', 'tcp:', 'tcpin:', '/dev/')):
        raise ValueError(f'connection URL {url!r}: use udpin:, udpout:, tcp:, tcpin: or '
                         'serial:DEVICE:BAUD')
    conn = mavutil.mavlink_connection(
        url, baud=baud, source_system=source_system, source_component=source_component,
        autoreconnect=url.startswith('tcp:'))
    if conn.WIRE_PROTOCOL_VERSION != '2.0':
        raise RuntimeError('pymavlink was loaded without MAVLink 2 (set MAVLINK20=1 before '
                           'the first pymavlink import)')
    return conn


# ----------------------------------------------------------------------------- parameters
OUTPUT_PARAMS = output_parameters()
"""Flat parameter names (shared by the bridge's ROS parameters and sim_vehicle's
``--config``) with their defaults, from the bridge's parameter table."""


def output_config(params: dict) -> OutputConfig:
    """Build an OutputConfig from flat parameters (missing: :data:`OUTPUT_PARAMS`)."""
    unknown = set(params) - set(OUTPUT_PARAMS)
    if unknown:
        raise ValueError(f'unknown output parameters {sorted(unknown)}')
    p = {**OUTPUT_PARAMS, **params}
    pwm = PwmRange(int(p['pwm_min_us']), int(p['pwm_trim_us']), int(p['pwm_max_us']))
    full = float(p['surface_full_scale_deg'])
    return OutputConfig(
        mode=str(p['output_mode']),
        left=Channel(full, bool(p['left_reversed']), float(p['left_trim_deg']), pwm),
        right=Channel(full, bool(p['right_reversed']), float(p['right_trim_deg']), pwm),
        roll=Channel(float(p['rc_roll_full_stick_deg']), bool(p['rc_roll_reversed']),
                     float(p['rc_roll_trim_deg']), pwm),
        pitch=Channel(float(p['rc_pitch_full_stick_deg']), bool(p['rc_pitch_reversed']),
                      float(p['rc_pitch_trim_deg']), pwm),
        roll_channel=int(p['rc_roll_channel']), pitch_channel=int(p['rc_pitch_channel']),
        actuator_set=int(p['actuator_set_index']),
        left_actuator=int(p['actuator_left']), right_actuator=int(p['actuator_right']),
        control_group=int(p['control_group']),
        left_control=int(p['control_left']), right_control=int(p['control_right']),
        left_servo=int(p['servo_left']), right_servo=int(p['servo_right']),
        limit_deg=float(p['elevon_limit_deg']))


def read_messages(conn, limit: int = 500):
    """Messages waiting on a connection, without blocking (at most ``limit``).

    On UDP every datagram is parsed on its own: pymavlink parses a byte stream, so a
    truncated or garbage datagram would otherwise swallow the start of the next good
    one and can keep the parser out of step for many frames. Stream links (TCP,
    serial) keep pymavlink's stream parser. Parse failures come back as BAD_DATA.
    """
    from pymavlink import mavutil

    if not isinstance(conn, mavutil.mavudp):
        for _ in range(limit):
            msg = conn.recv_msg()
            if msg is None:
                return
            yield msg
        return
    mav = conn.mav
    for _ in range(limit):
        data = conn.recv()
        if not data:
            return
        mav.buf, mav.buf_index = bytearray(), 0  # drop what the last datagram left
        mav.expected_length = mavlink.HEADER_LEN_V1 + 2
        mav.have_prefix_error = False
        for msg in mav.parse_buffer(data) or ():
            if msg.get_type() != 'BAD_DATA':
                conn.post_message(msg)
            yield msg

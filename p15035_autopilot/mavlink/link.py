"""Pure logic of the MAVLink link: signing-key loading, link state, command freshness.

Nothing here imports pymavlink or rclpy, so it is unit-tested on its own and shared
by the ``mavlink_bridge`` node and the ``sim_vehicle`` executable.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
import os
import stat

SIGNING_KEY_BYTES = 32
"""Length of a MAVLink 2 signing secret key [bytes]."""

LINK_WAITING, LINK_UP, LINK_LOST = 'waiting', 'up', 'lost'


class SigningKeyError(ValueError):
    """A signing key file that must not be used (message never contains the key)."""


MIN_DISTINCT_KEY_BYTES = 12
"""A key with fewer distinct byte values is refused as low-entropy (all zero, 'KKKK...',
a repeated word). 32 random bytes have about 30 distinct values; fewer than 12 happens
with a probability below 1e-20."""


def _checked(key: bytes, path: str) -> bytes:
    distinct = len(set(key))
    if distinct < MIN_DISTINCT_KEY_BYTES:
        raise SigningKeyError(
            f'signing key file {path!r} holds a low-entropy key ({distinct} distinct byte '
            f'values, at least {MIN_DISTINCT_KEY_BYTES} needed): make one with '
            f'`head -c 32 /dev/urandom > {path}`')
    return key


def load_signing_key(path: str) -> bytes:
    """Read a 32-byte MAVLink 2 signing key from ``path``.

    The file holds either the 32 raw bytes or 64 hexadecimal digits (surrounding
    whitespace allowed). A file that group or others can access is refused, as
    ssh does for private keys, and so is anything that is not a regular file.

    Parameters
    ----------
    path : str
        Key file path.

    Returns
    -------
    bytes
        The 32-byte secret key.

    Raises
    ------
    SigningKeyError
        Missing, unreadable, wrongly sized or too permissive file, or a low-entropy
        key (fewer than :data:`MIN_DISTINCT_KEY_BYTES` distinct byte values: all zero,
        one repeated character). The message names the path and the problem, never
        the key.
    """
    try:
        st = os.stat(path)
    except OSError as exc:
        raise SigningKeyError(f'signing key file {path!r}: {exc.strerror}') from None
    if not stat.S_ISREG(st.st_mode):
        raise SigningKeyError(f'signing key file {path!r} is not a regular file')
    mode = stat.S_IMODE(st.st_mode)
    if mode & 0o077:
        raise SigningKeyError(
            f'signing key file {path!r} has permissions {mode:04o}: group and others must '
            f'have no access (chmod 600 {path})')
    try:
        with open(path, 'rb') as f:
            data = f.read(4 * SIGNING_KEY_BYTES)
    except OSError as exc:
        raise SigningKeyError(f'signing key file {path!r}: {exc.strerror}') from None
    if len(data) == SIGNING_KEY_BYTES:
        return _checked(data, path)
    text = data.strip()
    if len(text) == 2 * SIGNING_KEY_BYTES:
        try:
            key = bytes.fromhex(text.decode('ascii'))
        except (UnicodeDecodeError, ValueError):
            pass
        else:
            return _checked(key, path)
    raise SigningKeyError(
        f'signing key file {path!r} must hold {SIGNING_KEY_BYTES} raw bytes or '
        f'{2 * SIGNING_KEY_BYTES} hex digits ({len(data)} bytes read)')


@dataclass(frozen=True)
class VehicleInfo:
    """What the vehicle's HEARTBEAT says about it.

    Parameters
    ----------
    system_id, component_id : int
        MAVLink source ids of the autopilot.
    autopilot : int
        MAV_AUTOPILOT value (3 = ArduPilot, 12 = PX4).
    vehicle_type : int
        MAV_TYPE value (1 = fixed wing).
    base_mode : int
        MAV_MODE_FLAG bits.
    custom_mode : int
        Autopilot-specific mode number.
    """

    system_id: int
    component_id: int
    autopilot: int
    vehicle_type: int
    base_mode: int = 0
    custom_mode: int = 0


AUTOPILOT_NAMES = {0: 'generic', 3: 'ardupilotmega', 8: 'invalid', 12: 'px4'}
MAV_AUTOPILOT_INVALID = 8
MAV_TYPE_GCS = 6
MAV_TYPE_ONBOARD_CONTROLLER = 18


MAV_AUTOPILOT_ARDUPILOTMEGA = 3
MAV_AUTOPILOT_PX4 = 12
MAV_MODE_FLAG_SAFETY_ARMED = 128
ARDUPILOT_PLANE_MANUAL = 0
PX4_MAIN_MODE_OFFBOARD = 6
PX4_MAIN_MODES = {1: 'MANUAL', 2: 'ALTCTL', 3: 'POSCTL', 4: 'AUTO', 5: 'ACRO', 6: 'OFFBOARD',
                  7: 'STABILIZED', 8: 'RATTITUDE'}


def command_refusal(vehicle: VehicleInfo | None, require_armed: bool = True) -> str:
    """Why the vehicle would not take surface commands now ('' if it would).

    Armed (MAV_MODE_FLAG_SAFETY_ARMED in the heartbeat's base_mode, unless not
    ``require_armed``) and in the mode that hands the surfaces to a companion:
    PX4 OFFBOARD (main mode 6 in bits 16-23 of custom_mode); ArduPilot Plane MANUAL
    (custom_mode 0: RC_CHANNELS_OVERRIDE goes straight to its elevon mixer). Other
    autopilots: armed is enough.
    """
    if vehicle is None:
        return 'no vehicle heartbeat'
    if require_armed and not vehicle.base_mode & MAV_MODE_FLAG_SAFETY_ARMED:
        return 'vehicle disarmed'
    if vehicle.autopilot == MAV_AUTOPILOT_PX4:
        main = (vehicle.custom_mode >> 16) & 0xFF
        if main != PX4_MAIN_MODE_OFFBOARD:
            return f'PX4 in {PX4_MAIN_MODES.get(main, f"main mode {main}")}, not OFFBOARD'
    elif vehicle.autopilot == MAV_AUTOPILOT_ARDUPILOTMEGA:
        if vehicle.custom_mode != ARDUPILOT_PLANE_MANUAL:
            return f'ArduPilot Plane in mode {vehicle.custom_mode}, not MANUAL (0)'
    return ''


def is_autopilot_heartbeat(autopilot: int, vehicle_type: int) -> bool:
    """Tell whether a heartbeat comes from a flight controller (not a GCS/companion)."""
    return autopilot != MAV_AUTOPILOT_INVALID and vehicle_type not in (
        MAV_TYPE_GCS, MAV_TYPE_ONBOARD_CONTROLLER)


@dataclass
class LinkMonitor:
    """Link state from the vehicle's heartbeats: ``waiting`` -> ``up`` <-> ``lost``.

    Parameters
    ----------
    timeout_s : float
        No vehicle heartbeat for this long [s] means the link is lost.
    vehicle_system_id : int
        System id to lock on; 0 locks on the first autopilot heard.
    """

    timeout_s: float = 3.0
    vehicle_system_id: int = 0
    state: str = field(default=LINK_WAITING, init=False)
    vehicle: VehicleInfo | None = field(default=None, init=False)
    last_heartbeat_s: float = field(default=-math.inf, init=False)
    losses: int = field(default=0, init=False)
    recoveries: int = field(default=0, init=False)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.timeout_s) and self.timeout_s > 0):
            raise ValueError(f'timeout_s > 0 failed (timeout_s = {self.timeout_s})')
        if not 0 <= self.vehicle_system_id <= 255:
            raise ValueError('vehicle_system_id must be in 0..255')

    def accepts(self, system_id: int) -> bool:
        """Tell whether traffic from ``system_id`` is the vehicle's (any, before lock-on)."""
        if self.vehicle is not None:
            return system_id == self.vehicle.system_id
        return self.vehicle_system_id in (0, system_id)

    def on_heartbeat(self, now_s: float, info: VehicleInfo) -> str | None:
        """Feed one heartbeat; returns ``'up'`` or ``'recovered'`` on a transition.

        Heartbeats from GCSs, companions, other system ids or (once locked) other
        components are ignored.
        """
        if not is_autopilot_heartbeat(info.autopilot, info.vehicle_type):
            return None
        if not self.accepts(info.system_id):
            return None
        if self.vehicle is not None and info.component_id != self.vehicle.component_id:
            return None
        self.vehicle = info
        self.last_heartbeat_s = now_s
        if self.state == LINK_UP:
            return None
        event = 'up' if self.state == LINK_WAITING else 'recovered'
        if event == 'recovered':
            self.recoveries += 1
        self.state = LINK_UP
        return event

    def update(self, now_s: float) -> str | None:
        """Check the timeout; returns ``'lost'`` on the transition."""
        if self.state == LINK_UP and now_s - self.last_heartbeat_s > self.timeout_s:
            self.state = LINK_LOST
            self.losses += 1
            return 'lost'
        return None

    @property
    def up(self) -> bool:
        """Tell whether the vehicle's heartbeat is fresh (call :meth:`update` first)."""
        return self.state == LINK_UP


@dataclass
class FreshCommand:
    """The controller's latest surface command and its age.

    Parameters
    ----------
    timeout_s : float
        A command older than this [s] is stale and must not be sent.
    """

    timeout_s: float = 0.5
    left_deg: float = 0.0
    right_deg: float = 0.0
    received_s: float = field(default=-math.inf, init=False)

    def update(self, now_s: float, left_deg: float, right_deg: float) -> bool:
        """Store a command; refuses (returns False) a non-finite one."""
        if not (math.isfinite(left_deg) and math.isfinite(right_deg)):
            return False
        self.left_deg, self.right_deg, self.received_s = left_deg, right_deg, now_s
        return True

    def fresh(self, now_s: float) -> bool:
        """Tell whether the last command is younger than ``timeout_s``."""
        return now_s - self.received_s <= self.timeout_s

"""sim_vehicle: a simulated fixed-wing autopilot that speaks MAVLink 2 (no rclpy).

It runs the P15035 plant (``--plant linear``: :mod:`p15035_autopilot.model.plant`, built
from :class:`p15035_autopilot.sim.simulation.PlantOptions`, at 5 Hz) or the JSBSim X8 of
``p15035 fly`` (``--plant jsbsim``: :class:`~p15035_autopilot.flight.fly.FlightPlant`, its
longitudinal hold and turbulence, at ``--rate-hz``) in real time (or faster with
``--speedup``) and behaves towards the link like ArduPilot Plane or PX4:

- HEARTBEAT at 1 Hz as MAV_TYPE_FIXED_WING with the chosen autopilot type, armed
  (``--disarmed``: not) in the mode that hands the surfaces to a companion (ArduPilot
  Plane MANUAL, PX4 OFFBOARD); MAV_CMD_COMPONENT_ARM_DISARM and MAV_CMD_DO_SET_MODE
  change both (the surfaces move whatever the state: a bridge must not send);
- SYS_STATUS at 1 Hz; SERVO_OUTPUT_RAW after every step: the surfaces' PWM (the bridge's
  channel mapping);
- ATTITUDE (and ATTITUDE_QUATERNION) at the rate asked with
  MAV_CMD_SET_MESSAGE_INTERVAL, NED/FRD, radians; COMMAND_ACK to every COMMAND_LONG;
- accepts the four output modes of :mod:`msg_adapters.mavlink` with one channel
  mapping (``--config`` reads it from the bridge's YAML); an RC override lapses after
  ``--rc-override-time-s`` as ArduPilot's RC_OVERRIDE_TIME does;
- NAMED_VALUE_FLOAT debug values each step: ``dD`` (applied elevon difference [deg]),
  ``cmds`` (commands accepted), ``rej_unsig``, ``rej_sig``, ``rej_replay``, ``bad``;
- optional MAVLink 2 signing (``--signing-key-file``).

A command computed from the ATTITUDE sent after step k is applied as u(k) at the next
step boundary, so the loop through MAVLink has no extra sample of delay. The JSBSim
vehicle flies its own longitudinal hold (as ArduPilot's TECS would) and takes the
commanded difference dD = left - right, mixed dL = dA + dD/2, dR = dA - dD/2; a flight
that leaves the envelope stops stepping and says why.
"""

from __future__ import annotations

import csv
import logging
import math
import time

from msg_adapters import mavlink as mavadapt
from msg_adapters.signing import SigningGuard
from p15035_autopilot.model.plant import TAU_S
from p15035_autopilot.params.tables import plant_options
from scipy.spatial.transform import Rotation
import yaml

mavlink = mavadapt.mavlink
log = logging.getLogger('sim_vehicle')

AUTOPILOTS = {'ardupilotmega': mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA,
              'px4': mavlink.MAV_AUTOPILOT_PX4}
# The mode a companion commands the surfaces in: ArduPilot Plane MANUAL (custom mode 0),
# PX4 OFFBOARD (main mode 6 in bits 16-23).
COMMAND_MODE = {'ardupilotmega': 0, 'px4': 6 << 16}
STREAMABLE = (mavlink.MAVLINK_MSG_ID_ATTITUDE, mavlink.MAVLINK_MSG_ID_ATTITUDE_QUATERNION)


def load_output_params(path: str) -> dict:
    """Flat output parameters from a ROS parameter YAML (any node's ros__parameters)."""
    with open(path) as f:
        doc = yaml.safe_load(f) or {}
    params = {}
    for section in doc.values():
        if isinstance(section, dict) and isinstance(section.get('ros__parameters'), dict):
            params.update(section['ros__parameters'])
    return {k: v for k, v in params.items() if k in mavadapt.OUTPUT_PARAMS}


class FlightVehiclePlant:
    """The JSBSim aircraft as sim_vehicle steps it (measure/advance, and the full attitude).

    Parameters
    ----------
    aircraft : str
        Aircraft name or XML path.
    rate_hz, fdm_rate_hz : float
        Loop and FDM rates [Hz]; the FDM rate a whole multiple of the loop rate.
    turbulence : str
        Turbulence level.
    seed : int
        Turbulence seed.
    """

    def __init__(self, aircraft: str, rate_hz: float, fdm_rate_hz: float, turbulence: str,
                 seed: int) -> None:
        from ..flight.aircraft import find_aircraft
        from ..flight.fly import FlightPlant
        steps = fdm_rate_hz / rate_hz
        if abs(steps - round(steps)) > 1e-9 or round(steps) < 1:
            raise ValueError(f'--fdm-rate-hz {fdm_rate_hz:g} must be a whole multiple of '
                             f'--rate-hz {rate_hz:g}')
        self.craft = FlightPlant(find_aircraft(aircraft), fdm_rate_hz, turbulence, seed,
                                 int(round(steps)))
        self.k = 0
        self.stopped = ''

    def measure(self) -> tuple[float, float]:
        """Roll and heading from the start heading [deg]."""
        return self.craft.measure()

    def advance(self, dD_deg: float) -> None:
        """Hold dD for one sample (nothing once the flight left its envelope)."""
        if self.stopped:
            return
        self.craft.advance(dD_deg)
        self.k += 1
        self.stopped = self.craft.outside()
        if self.stopped:
            log.error('flight left the envelope (%s): stopped at sample %d', self.stopped,
                      self.k)

    def attitude(self) -> tuple:
        """(roll, pitch, yaw [rad] NED, p, q, r [rad/s] FRD) of the aircraft now."""
        st = self.craft.state()
        return (*(math.radians(v) for v in (st.phi_deg, st.theta_deg, st.psi_deg)),
                *(math.radians(v) for v in (st.p_deg_s, st.q_deg_s, st.r_deg_s)))

    def surfaces(self) -> tuple[float, float]:
        """Elevon commands the FDM got [deg] (dA of the hold plus dD / 2)."""
        cmd = self.craft.command
        return cmd.left_deg, cmd.right_deg


class SimVehicle:
    """The vehicle: plant, command inputs, telemetry streams (one thread)."""

    def __init__(self, args, cfg: mavadapt.OutputConfig, key) -> None:
        self.args, self.cfg = args, cfg
        plant = getattr(args, 'plant', 'linear')
        if plant == 'jsbsim':
            self.tau_s = 1.0 / args.rate_hz
            self.plant = FlightVehiclePlant(args.aircraft, args.rate_hz, args.fdm_rate_hz,
                                            args.turbulence, args.seed)
        else:
            self.tau_s = TAU_S
            options = plant_options({'model': args.model,
                                     'disturbance_deg': args.disturbance_deg,
                                     'noise_deg': args.noise_deg, 'seed': args.seed})
            self.plant = options.build(args.x0, TAU_S)
        self.conn = mavadapt.connect(args.url, source_system=args.system_id,
                                     source_component=args.component_id)
        self.guard = SigningGuard(self.conn, key) if key is not None else None
        self.period_s = self.tau_s / args.speedup
        self.intervals_s = {mid: (1.0 / args.attitude_rate_hz if args.attitude_rate_hz
                                  else None) for mid in STREAMABLE}
        self.next_stream_s = dict.fromkeys(STREAMABLE, 0.0)
        self.left_deg = self.right_deg = 0.0
        self.rc_time_s = -math.inf
        self.rc_active = False
        self.commands = 0
        self.changed_s = math.nan
        self.bad_frames = 0
        self.armed = not getattr(args, 'disarmed', False)
        self.custom_mode = COMMAND_MODE[args.autopilot]
        self.t0 = time.monotonic()
        self.prev_y = self.plant.measure()
        self.y = self.prev_y
        self.csv = None
        if args.log_csv:
            self.csv_file = open(args.log_csv, 'w', newline='')
            self.csv = csv.writer(self.csv_file)
            self.csv.writerow(['k', 't_s', 'wall_s', 'phi_deg', 'psi_deg', 'dL_deg',
                               'dR_deg', 'dD_deg', 'commands', 'command_age_s', 'armed',
                               'monotonic_s'])

    # -- time ---------------------------------------------------------------------------
    def boot_ms(self) -> int:
        return int((time.monotonic() - self.t0) * 1000) & 0xFFFFFFFF

    # -- inputs -------------------------------------------------------------------------
    def applied(self, now_s: float) -> tuple[float, float]:
        """Surface deflections the plant sees now [deg] (an RC override may have lapsed)."""
        if self.rc_active and now_s - self.rc_time_s > self.args.rc_override_time_s:
            self.rc_active = False
            self.left_deg = self.right_deg = 0.0
        return self.cfg.clamp(self.left_deg), self.cfg.clamp(self.right_deg)

    def handle(self, msg, now_s: float) -> None:
        kind = msg.get_type()
        if kind == 'BAD_DATA':
            self.bad_frames += 1
            return
        target = getattr(msg, 'target_system', None)
        if target is not None and target not in (0, self.args.system_id):
            return
        if kind == 'COMMAND_LONG':
            self.handle_command(msg)
            return
        surfaces = mavadapt.decode(self.cfg, msg)
        if surfaces is None:
            return
        if kind == 'RC_CHANNELS_OVERRIDE':
            if surfaces.released:
                self.rc_active = False
                self.left_deg = self.right_deg = 0.0
                self.commands += 1
                return
            self.rc_active, self.rc_time_s = True, now_s
        self.apply(surfaces)

    def apply(self, surfaces: mavadapt.Surfaces) -> None:
        if surfaces.left_deg is None and surfaces.right_deg is None:
            return
        before = (self.left_deg, self.right_deg)
        if surfaces.left_deg is not None:
            self.left_deg = surfaces.left_deg
        if surfaces.right_deg is not None:
            self.right_deg = surfaces.right_deg
        if (self.left_deg, self.right_deg) != before:
            self.changed_s = time.monotonic()   # a new value (not a re-send)
        self.commands += 1

    def handle_command(self, msg) -> None:
        result = mavlink.MAV_RESULT_UNSUPPORTED
        if msg.command == mavlink.MAV_CMD_SET_MESSAGE_INTERVAL:
            mid, interval_us = msg.param1, msg.param2
            if mid in STREAMABLE and math.isfinite(interval_us):
                mid = int(mid)
                # -1 disables, 0 restores the default (5 Hz here), > 0 is an interval.
                self.intervals_s[mid] = (None if interval_us < 0 else self.tau_s
                                         if interval_us == 0 else interval_us * 1e-6)
                self.next_stream_s[mid] = 0.0
                result = mavlink.MAV_RESULT_ACCEPTED
            else:
                result = mavlink.MAV_RESULT_DENIED
        elif msg.command == mavlink.MAV_CMD_COMPONENT_ARM_DISARM:
            self.armed = msg.param1 == 1.0
            log.info('%s', 'armed' if self.armed else 'disarmed')
            self.heartbeat()  # tell the link now, not at the next 1 Hz beat
            result = mavlink.MAV_RESULT_ACCEPTED
        elif msg.command == mavlink.MAV_CMD_DO_SET_MODE and math.isfinite(msg.param2):
            # ArduPilot: param2 is the custom mode; PX4: param2 main mode, param3 sub mode.
            self.custom_mode = (int(msg.param2) if self.args.autopilot == 'ardupilotmega'
                                else int(msg.param2) << 16 | int(msg.param3 or 0) << 24)
            log.info('custom mode %d', self.custom_mode)
            self.heartbeat()
            result = mavlink.MAV_RESULT_ACCEPTED
        elif msg.command in (mavlink.MAV_CMD_DO_SET_ACTUATOR, mavlink.MAV_CMD_DO_SET_SERVO):
            surfaces = mavadapt.decode(self.cfg, msg)
            if surfaces is None:
                result = mavlink.MAV_RESULT_DENIED
            else:
                self.apply(surfaces)
                result = mavlink.MAV_RESULT_ACCEPTED
        self.send(mavlink.MAVLink_command_ack_message(
            msg.command, result, 0, 0, msg.get_srcSystem(), msg.get_srcComponent()))

    # -- outputs ------------------------------------------------------------------------
    def send(self, msg) -> None:
        try:
            self.conn.mav.send(msg)
        except OSError as exc:  # peer not there yet (udp ICMP), tcp reset, ...
            log.debug('send failed: %s', exc)

    def heartbeat(self) -> None:
        base = (mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
                | mavlink.MAV_MODE_FLAG_MANUAL_INPUT_ENABLED
                | (mavlink.MAV_MODE_FLAG_SAFETY_ARMED if self.armed else 0))
        self.send(mavlink.MAVLink_heartbeat_message(
            mavlink.MAV_TYPE_FIXED_WING, AUTOPILOTS[self.args.autopilot], base,
            self.custom_mode, mavlink.MAV_STATE_ACTIVE if self.armed else
            mavlink.MAV_STATE_STANDBY, 3))
        self.sys_status()

    def sys_status(self) -> None:
        """SYS_STATUS: gyro, accelerometer and attitude present, enabled and healthy."""
        sensors = (mavlink.MAV_SYS_STATUS_SENSOR_3D_GYRO | mavlink.MAV_SYS_STATUS_SENSOR_3D_ACCEL
                   | mavlink.MAV_SYS_STATUS_AHRS)
        healthy = sensors if not getattr(self.plant, 'stopped', '') else 0
        self.send(mavlink.MAVLink_sys_status_message(
            sensors, sensors, healthy, 0, 12600, -1, -1, 0, 0, 0, 0, 0, 0))

    def servo_output(self, left_deg: float, right_deg: float) -> None:
        """SERVO_OUTPUT_RAW: the surfaces' PWM on the bridge's servo outputs."""
        pwm = [0] * 16
        pwm[self.cfg.left_servo - 1] = self.cfg.left.to_pwm(left_deg)
        pwm[self.cfg.right_servo - 1] = self.cfg.right.to_pwm(right_deg)
        self.send(mavlink.MAVLink_servo_output_raw_message(
            (self.boot_ms() * 1000) & 0xFFFFFFFF, 0, *pwm))

    def attitude(self, mid: int) -> None:
        if hasattr(self.plant, 'attitude'):
            phi, theta, yaw, p, q, r = self.plant.attitude()
            yaw = math.atan2(math.sin(yaw), math.cos(yaw))
        else:
            phi, psi = (math.radians(v) for v in self.y)
            theta = q = 0.0
            yaw = math.atan2(math.sin(psi), math.cos(psi))
            p, r = (math.radians(a - b) / self.tau_s for a, b in zip(self.y, self.prev_y))
        if mid == mavlink.MAVLINK_MSG_ID_ATTITUDE:
            self.send(mavlink.MAVLink_attitude_message(self.boot_ms(), phi, theta, yaw,
                                                       p, q, r))
        else:
            x, y, z, w = Rotation.from_euler('ZYX', [yaw, theta, phi]).as_quat()
            self.send(mavlink.MAVLink_attitude_quaternion_message(
                self.boot_ms(), w, x, y, z, p, q, r))

    def debug_values(self, dD_deg: float) -> None:
        signing = self.guard.counters if self.guard else None
        values = {'dD': dD_deg, 'cmds': self.commands, 'bad': self.bad_frames,
                  'rej_unsig': signing.unsigned_rejected if signing else 0,
                  'rej_sig': signing.bad_signature if signing else 0,
                  'rej_replay': signing.replayed if signing else 0}
        for name, value in values.items():
            self.send(mavlink.MAVLink_named_value_float_message(
                self.boot_ms(), name.encode(), float(value)))

    def stream_due(self, now_s: float, on_step: bool) -> None:
        """Send the streams that are due; intervals are in simulated seconds."""
        for mid, interval in self.intervals_s.items():
            if interval is None:
                continue
            if interval >= self.tau_s - 1e-9:
                # Aligned with the plant: right after every n-th step.
                every = max(1, round(interval / self.tau_s))
                if on_step and self.plant.k % every == 0:
                    self.attitude(mid)
            elif now_s >= self.next_stream_s[mid]:
                self.attitude(mid)
                self.next_stream_s[mid] = now_s + interval / self.args.speedup

    def step(self, now_s: float) -> None:
        if getattr(self.args, 'wait_for_command', False) and self.commands == 0:
            return  # held at its start (trim) until the first command: the flight starts then
        left, right = self.applied(now_s)
        dD = left - right
        self.plant.advance(dD)
        self.prev_y, self.y = self.y, self.plant.measure()
        self.debug_values(dD)
        surfaces = getattr(self.plant, 'surfaces', None)
        self.servo_output(*(surfaces() if surfaces else (left, right)))
        if self.csv:
            k = self.plant.k
            self.csv.writerow([k, repr(round(k * self.tau_s, 6)), f'{now_s - self.t0:.3f}',
                               repr(float(self.y[0])), repr(float(self.y[1])),
                               repr(left), repr(right), repr(dD), self.commands,
                               f'{now_s - self.changed_s:.4f}', int(self.armed),
                               f'{now_s:.6f}'])

    # -- loop ---------------------------------------------------------------------------
    def run(self, stop) -> None:
        next_step = next_hb = time.monotonic()
        end = None if self.args.duration_s is None else next_step + self.args.duration_s
        first = True
        while not stop():
            now = time.monotonic()
            if end is not None and now >= end:
                return
            if now >= next_hb:
                self.heartbeat()
                next_hb += 1.0
            on_step = now >= next_step
            if on_step:
                if not first:
                    self.step(now)
                first = False
                next_step += self.period_s
                if next_step < now:  # fell behind (suspended): resynchronise
                    next_step = now + self.period_s
            self.stream_due(now, on_step)
            timed = [self.next_stream_s[mid] for mid, i in self.intervals_s.items()
                     if i is not None and i < self.tau_s - 1e-9]
            wake = min([next_step, next_hb, *timed]) - time.monotonic()
            self.receive(max(0.0, min(wake, 0.05)))

    def receive(self, timeout_s: float) -> None:
        try:
            self.conn.select(timeout_s)
        except (OSError, ValueError):
            time.sleep(timeout_s)
        try:
            for msg in mavadapt.read_messages(self.conn):
                try:
                    self.handle(msg, time.monotonic())
                except (ValueError, TypeError, AttributeError, OverflowError) as exc:
                    self.bad_frames += 1  # a well-formed frame with unusable fields
                    log.debug('dropped %s: %s', msg.get_type(), exc)
        except Exception as exc:  # noqa: BLE001 - a hostile link must never kill us
            self.bad_frames += 1
            log.debug('receive error: %s', exc)

    def close(self) -> None:
        if self.csv:
            self.csv_file.close()
        self.conn.close()

"""mavlink_bridge: the ROS controller <-> a PX4 / ArduPilot autopilot over MAVLink 2.

Subscribes ``elevons`` (sensor_msgs/JointState, left_elevon/right_elevon [rad]) and
publishes ``imu`` (sensor_msgs/Imu, ENU/FLU, from ATTITUDE) and ``/diagnostics``.
Frames, units and output encodings live in :mod:`msg_adapters.mavlink`; link state and
key loading in :mod:`p15035_autopilot.mavlink.link`; signing in
:mod:`msg_adapters.signing`. The connection is polled non-blocking from a timer, so
the executor never waits on MAVLink.

Commands reach the vehicle only while all of these hold (else nothing is sent, an RC
override is released, and ``/diagnostics`` says which one fails): the link is up, the
elevons command is fresh, the managed controller ``controller_node`` is active (its
``transition_event`` topic, and GetState asked every ``STATE_POLL_S``; unknown after two
unanswered), and the vehicle's heartbeat says armed in the mode that hands the surfaces to
a companion (:func:`~p15035_autopilot.mavlink.link.command_refusal`: PX4 OFFBOARD,
ArduPilot Plane MANUAL).

``~/arm`` (std_srvs/SetBool, MAVROS's ``cmd/arming`` habit) sends
MAV_CMD_COMPONENT_ARM_DISARM to the vehicle; the heartbeat then tells whether it armed.
"""

from __future__ import annotations

import math
import time

from diagnostic_msgs.msg import DiagnosticArray
from lifecycle_msgs.msg import TransitionEvent
from lifecycle_msgs.srv import GetState
from msg_adapters import mavlink as mavadapt
from msg_adapters.ros import diagnostic_array, InvalidCommand, joint_state_to_elevons
from msg_adapters.signing import SigningGuard
from p15035_autopilot.mavlink.link import (AUTOPILOT_NAMES, command_refusal, FreshCommand,
                                           LinkMonitor, load_signing_key,
                                           MAV_MODE_FLAG_SAFETY_ARMED, SigningKeyError,
                                           VehicleInfo)
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.node import Node
from sensor_msgs.msg import Imu, JointState
from std_srvs.srv import SetBool

from .params import declare, on_set_validator
from .spin import run_node

mavlink = mavadapt.mavlink
STATE_POLL_S = 0.5


class MavlinkBridge(Node):
    """ROS <-> MAVLink bridge node (see the module docstring)."""

    def __init__(self) -> None:
        # Undeclared names reach the on-set validator, which refuses them naming the name.
        super().__init__('mavlink_bridge', allow_undeclared_parameters=True)
        p = self._declare_all()
        self.output = mavadapt.output_config({k: p[k] for k in mavadapt.OUTPUT_PARAMS})
        self.p = p
        key = self._signing_key()
        self.conn = mavadapt.connect(p['connection_url'], source_system=p['system_id'],
                                     source_component=p['component_id'], baud=p['baud'])
        self.guard = SigningGuard(self.conn, key, p['signing_link_id']) if key else None
        self.link = LinkMonitor(p['link_timeout_s'], p['vehicle_system_id'])
        self.command = FreshCommand(p['command_timeout_s'])
        self.counts = dict.fromkeys((
            'heartbeats_rx', 'attitude_rx', 'imu_published', 'attitude_rejected',
            'bad_frames', 'other_system_msgs', 'commands_sent', 'command_acks',
            'command_nacks', 'releases_sent', 'elevons_rejected', 'interval_requests'), 0)
        self.last_attitude_s = -math.inf
        self.last_sent_s = -math.inf
        self.overriding = False
        self.controller_state = 'unknown'  # lifecycle label of controller_node
        self.refusal = ''  # why commands are not sent ('' while they are)
        self.imu_pub = self.create_publisher(Imu, 'imu', 10)
        self.diag_pub = self.create_publisher(DiagnosticArray, '/diagnostics', 10)
        self.create_subscription(JointState, 'elevons', self._on_elevons, 10)
        self.create_timer(1.0 / p['poll_rate_hz'], self._poll)
        self.create_timer(1.0, self._heartbeat)
        self.create_timer(1.0 / p['command_rate_hz'], self._resend)
        self.create_timer(1.0, self._publish_diagnostics)
        self.create_service(SetBool, '~/arm', self._on_arm)
        self.state_client = None
        if p['controller_node']:
            name = p['controller_node']
            self.create_subscription(TransitionEvent, f'{name}/transition_event',
                                     self._on_transition, 10)
            self.state_client = self.create_client(GetState, f'{name}/get_state')
            self._state_future, self._state_misses = None, 0
            self.create_timer(STATE_POLL_S, self._poll_controller_state)
        self.get_logger().info(
            f"MAVLink 2 on {p['connection_url']} as {p['system_id']}/{p['component_id']}, "
            f"output {self.output.mode}, ATTITUDE at {p['attitude_rate_hz']:g} Hz, "
            f"signing {'ON' if key else 'OFF'}; in: {self.resolve_topic_name('elevons')}, "
            f"out: {self.resolve_topic_name('imu')}, /diagnostics "
            '[reliable, volatile, keep_last 10]; real time (wall-clock timers); commands '
            'sent only while '
            + (f"{self.resolve_topic_name(p['controller_node'])} is active"
               if p['controller_node'] else 'fresh')
            + (' and the vehicle is armed in its companion mode' if p['require_armed'] else ''))

    # -- the controller's lifecycle -----------------------------------------------------
    def _on_transition(self, msg: TransitionEvent) -> None:
        self._controller_is(msg.goal_state.label)

    def _poll_controller_state(self) -> None:
        """Ask GetState (async); two polls unanswered (1 s) make the state unknown."""
        future = self._state_future
        if future is not None and not future.done():
            self._state_misses += 1
            if self._state_misses < 2:
                return  # a loaded machine: give it one more period
            future.cancel()
            self._controller_is('unknown')
        self._state_misses = 0
        if not self.state_client.service_is_ready():
            self._controller_is('unknown')
            return
        self._state_future = self.state_client.call_async(GetState.Request())
        self._state_future.add_done_callback(
            lambda f: f.result() is not None and self._controller_is(
                f.result().current_state.label))

    def _controller_is(self, label: str) -> None:
        if label != self.controller_state:
            self.get_logger().debug(f"{self.p['controller_node']} lifecycle state "
                                    f'{self.controller_state} -> {label}')
            self.controller_state = label

    # -- parameters ---------------------------------------------------------------------
    def _declare_all(self) -> dict:
        """Declare the table's parameters (all read only); refuse a bad value at start-up."""
        values = declare(self, 'mavlink_bridge')
        self.add_on_set_parameters_callback(on_set_validator(
            'mavlink_bridge', lambda: values, log=self.get_logger().warning))
        return values

    def _signing_key(self) -> bytes | None:
        if self.p['signing'] == 'disabled':
            self.get_logger().warning(
                'MAVLink signing is OFF (signing:=disabled): unsigned frames are sent and '
                'accepted, anyone on the link can command the surfaces')
            return None
        path = self.p['signing_key_file']
        if not path:
            raise SigningKeyError('signing is required but signing_key_file is empty: give '
                                  'a 32-byte key file (chmod 600), or set signing:=disabled')
        key = load_signing_key(path)
        self.get_logger().info(f'MAVLink signing ON with the key in {path!r}; unsigned, '
                               'wrongly signed and replayed frames are rejected')
        return key

    # -- MAVLink in ---------------------------------------------------------------------
    def _poll(self) -> None:
        now = time.monotonic()
        try:
            for msg in mavadapt.read_messages(self.conn):
                try:
                    self._handle(msg, now)
                except Exception as exc:  # noqa: BLE001 - one odd frame must not stop us
                    self.counts['bad_frames'] += 1
                    self.get_logger().debug(f'dropped {msg.get_type()}: {exc}')
        except Exception as exc:  # noqa: BLE001 - a hostile link must never kill the node
            self.counts['bad_frames'] += 1
            self.get_logger().debug(f'receive error: {exc}')
        if self.link.update(now) == 'lost':
            self.get_logger().error(
                f'link lost: no vehicle heartbeat for {self.link.timeout_s:g} s; '
                'commanding stopped')
            self._release()

    def _handle(self, msg, now: float) -> None:
        kind = msg.get_type()
        if kind == 'BAD_DATA':
            if 'signature' not in str(getattr(msg, 'reason', '')):
                self.counts['bad_frames'] += 1
            return
        src, comp = msg.get_srcSystem(), msg.get_srcComponent()
        if kind == 'HEARTBEAT':
            self.counts['heartbeats_rx'] += 1
            info = VehicleInfo(src, comp, msg.autopilot, msg.type, msg.base_mode,
                               msg.custom_mode)
            event = self.link.on_heartbeat(now, info)
            if event:
                name = AUTOPILOT_NAMES.get(info.autopilot, str(info.autopilot))
                self.get_logger().info(
                    f'vehicle {"found" if event == "up" else "back (link recovered)"}: '
                    f'system {src} component {comp}, autopilot {name}, type {info.vehicle_type}, '
                    f'mode {info.custom_mode}')
                self._request_attitude()
            elif not self.link.accepts(src):
                self.counts['other_system_msgs'] += 1
            return
        vehicle = self.link.vehicle
        if vehicle is None or src != vehicle.system_id:
            self.counts['other_system_msgs'] += 1
            return
        if kind == 'ATTITUDE' and comp == vehicle.component_id:
            self.counts['attitude_rx'] += 1
            imu = mavadapt.imu_from_attitude(msg, self.get_clock().now().to_msg())
            if imu is None:
                self.counts['attitude_rejected'] += 1
                return
            self.last_attitude_s = now
            self.imu_pub.publish(imu)
            self.counts['imu_published'] += 1
        elif kind == 'COMMAND_ACK' and msg.command in (
                mavlink.MAV_CMD_DO_SET_ACTUATOR, mavlink.MAV_CMD_DO_SET_SERVO,
                mavlink.MAV_CMD_SET_MESSAGE_INTERVAL):
            ok = msg.result == mavlink.MAV_RESULT_ACCEPTED
            self.counts['command_acks' if ok else 'command_nacks'] += 1

    # -- MAVLink out --------------------------------------------------------------------
    def _send(self, msg) -> None:
        try:
            self.conn.mav.send(msg)
        except OSError as exc:
            self.get_logger().debug(f'send failed: {exc}')

    def _target(self) -> tuple[int, int]:
        v = self.link.vehicle
        return (v.system_id, v.component_id) if v else (0, 0)

    def _heartbeat(self) -> None:
        self._send(mavlink.MAVLink_heartbeat_message(
            mavlink.MAV_TYPE_ONBOARD_CONTROLLER, mavlink.MAV_AUTOPILOT_INVALID, 0, 0,
            mavlink.MAV_STATE_ACTIVE, 3))
        # Ask again while the vehicle is up but ATTITUDE does not flow.
        if self.link.up and time.monotonic() - self.last_attitude_s > 2.0:
            self._request_attitude()

    def _on_arm(self, request: SetBool.Request, response: SetBool.Response):
        """Send MAV_CMD_COMPONENT_ARM_DISARM (the heartbeat says whether it took)."""
        if not self.link.up:
            response.success, response.message = False, f'refused: link {self.link.state}'
        else:
            sysid, compid = self._target()
            self._send(mavlink.MAVLink_command_long_message(
                sysid, compid, mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 0,
                1.0 if request.data else 0.0, 0, 0, 0, 0, 0, 0))
            response.success = True
            response.message = (f'{"arm" if request.data else "disarm"} sent to system '
                                f'{sysid}; its heartbeat tells the outcome')
        self.get_logger().info(f'arm {request.data}: {response.message}')
        return response

    def _request_attitude(self) -> None:
        sysid, compid = self._target()
        interval_us = 1e6 / self.p['attitude_rate_hz']
        self._send(mavlink.MAVLink_command_long_message(
            sysid, compid, mavlink.MAV_CMD_SET_MESSAGE_INTERVAL, 0,
            mavlink.MAVLINK_MSG_ID_ATTITUDE, interval_us, 0, 0, 0, 0, 0))
        self.counts['interval_requests'] += 1

    def _on_elevons(self, msg: JointState) -> None:
        try:
            left, right = joint_state_to_elevons(msg)
        except InvalidCommand as exc:
            self.counts['elevons_rejected'] += 1
            self.get_logger().warning(f'elevons rejected: {exc}', throttle_duration_sec=5.0)
            return
        self.command.update(time.monotonic(), left, right)
        self._send_command()

    def _why_not(self, now: float) -> str:
        """Why no command may be sent now ('' if it may)."""
        if not self.link.up:
            return f'link {self.link.state}'
        if self.p['controller_node'] and self.controller_state != 'active':
            return f"{self.p['controller_node']} {self.controller_state}, not active"
        refusal = command_refusal(self.link.vehicle, self.p['require_armed'])
        if refusal:
            return refusal
        if not self.command.fresh(now):
            return 'no fresh elevons command'
        return ''

    def _send_command(self) -> bool:
        now = time.monotonic()
        why = self._why_not(now)
        if why != self.refusal:
            if why:
                self.get_logger().info(f'not commanding: {why}')
            else:
                self.get_logger().info('commanding the vehicle')
            self.refusal = why
        if why:
            return False
        sysid, compid = self._target()
        for frame in mavadapt.encode(self.output, self.command.left_deg,
                                     self.command.right_deg, sysid, compid,
                                     time_usec=int(time.time() * 1e6)):
            self._send(frame)
            self.counts['commands_sent'] += 1
        self.last_sent_s = now
        self.overriding = self.output.mode == 'rc_override'
        return True

    def _resend(self) -> None:
        now = time.monotonic()
        if now - self.last_sent_s < 0.9 / self.p['command_rate_hz']:
            return
        if not self._send_command():
            self._release()

    def _release(self, log: bool = True) -> None:
        """Hand the RC channels back (rc_override), once per stop."""
        if self.overriding:
            sysid, compid = self._target()
            self._send(mavadapt.rc_release(self.output, sysid, compid))
            self.counts['releases_sent'] += 1
            self.overriding = False
            if log:
                self.get_logger().info('RC override released')

    def destroy_node(self) -> None:
        """Release an override and close the link, then destroy the node."""
        self._release(log=False)
        self.conn.close()
        super().destroy_node()

    # -- diagnostics --------------------------------------------------------------------
    def _publish_diagnostics(self) -> None:
        now = time.monotonic()
        fresh = self.command.fresh(now)
        if self.link.state == 'lost':
            level, text = 'ERROR', 'link lost: no vehicle heartbeat, commanding stopped'
        elif self.link.state == 'waiting':
            level, text = 'WARN', 'waiting for a vehicle heartbeat'
        elif now - self.last_attitude_s > 2.0:
            level, text = 'WARN', 'link up, no ATTITUDE'
        elif self._why_not(now):
            level, text = 'WARN', f'link up, not commanding: {self._why_not(now)}'
        else:
            level, text = 'OK', f'link up, commanding ({self.output.mode})'
        v = self.link.vehicle
        values = [('link', self.link.state), ('output_mode', self.output.mode),
                  ('vehicle_system_id', v.system_id if v else ''),
                  ('vehicle_component_id', v.component_id if v else ''),
                  ('autopilot', AUTOPILOT_NAMES.get(v.autopilot, v.autopilot) if v else ''),
                  ('custom_mode', v.custom_mode if v else ''),
                  ('link_losses', self.link.losses), ('link_recoveries', self.link.recoveries),
                  ('armed', bool(v.base_mode & MAV_MODE_FLAG_SAFETY_ARMED) if v else ''),
                  ('controller_state', self.controller_state or ''),
                  ('not_commanding', self._why_not(now)),
                  ('command_fresh', fresh), ('signing', 'on' if self.guard else 'off')]
        values += list(self.counts.items())
        if self.guard:
            c = self.guard.counters
            values += [('signed_accepted', c.accepted),
                       ('unsigned_rejected', c.unsigned_rejected),
                       ('bad_signature_rejected', c.bad_signature),
                       ('replay_rejected', c.replayed)]
        self.diag_pub.publish(diagnostic_array(
            self.get_clock().now().nanoseconds, f'{self.get_fully_qualified_name()}: link',
            self.p['connection_url'], level, text, values))


def main(args=None) -> int:
    """Run the bridge until SIGINT (exit 0); a bad configuration exits 1."""
    return run_node(MavlinkBridge, 'mavlink_bridge', args, config_errors=(
        SigningKeyError, ValueError, OSError, InvalidParameterTypeException,
        InvalidParameterValueException))


if __name__ == '__main__':
    raise SystemExit(main())

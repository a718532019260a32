"""px4_bridge: the controller graph on PX4's ROS 2 interface (px4_msgs over uXRCE-DDS).

Thin wiring around :mod:`msg_adapters.px4` (every conversion is there):

- ``fmu/out/vehicle_attitude`` (px4_msgs/VehicleAttitude, NED/FRD; best effort as PX4
  publishes it) -> ``imu`` (sensor_msgs/Imu, FLU in ENU, stamped with this node's
  clock), what the controller reads;
- ``elevons`` (sensor_msgs/JointState, rad, the controller's command) ->
  ``fmu/in/actuator_servos`` (px4_msgs/ActuatorServos, ``deflection /
  elevon_limit_deg`` on ``left_servo`` and ``right_servo``, the rest NaN);
- ``fmu/in/offboard_control_mode`` (``direct_actuator``) at ``offboard_rate_hz``, while
  the controller's commands flow (the last one less than ``command_timeout_s`` ago).
  PX4 enters offboard only on a running heartbeat and fails safe 0.5 s after it stops
  (COM_OF_LOSS_T), so a controller that stops commanding (deactivated, failed) hands
  the surfaces back to PX4's own failsafe within ``command_timeout_s`` + 0.5 s.

Topic names are relative: a namespace (``--ros-args -r __ns:=/px4_1``) follows PX4's
multi-vehicle ``/px4_1/fmu/...`` prefix. Parameters are read-only (a restart applies a
change); a bad value at start-up is one line and exit 1.
"""

from __future__ import annotations

import math
import time

from msg_adapters import px4
from msg_adapters import ros as adapters
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Imu, JointState

from .spin import run_node

PARAMETERS = (
    # name, default, unit, description, check (value -> bool), condition text
    ('elevon_limit_deg', 25.0, 'deg', 'deflection that maps to a servo setpoint of +-1',
     lambda v: 0.0 < v <= 90.0, '0 < elevon_limit_deg <= 90'),
    ('left_servo', 0, '', 'ActuatorServos output of the left elevon',
     lambda v: 0 <= v < px4.NUM_SERVOS, f'0 <= left_servo < {px4.NUM_SERVOS}'),
    ('right_servo', 1, '', 'ActuatorServos output of the right elevon',
     lambda v: 0 <= v < px4.NUM_SERVOS, f'0 <= right_servo < {px4.NUM_SERVOS}'),
    ('offboard_rate_hz', px4.OFFBOARD_RATE_HZ, 'Hz', 'OffboardControlMode heartbeat rate',
     lambda v: 2.0 < v <= 100.0, '2 < offboard_rate_hz <= 100 (PX4 needs > 2 Hz)'),
    ('command_timeout_s', 0.5, 's', 'heartbeat stops when no command came for this long',
     lambda v: 0.0 < v <= 10.0, '0 < command_timeout_s <= 10'),
)
RELIABLE_10 = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)


class Px4Bridge(Node):
    """VehicleAttitude -> imu; elevons -> ActuatorServos; OffboardControlMode heartbeat."""

    def __init__(self) -> None:
        super().__init__('px4_bridge')
        if px4.VehicleAttitude is None:
            raise ValueError(px4.MISSING)
        self.values = {}
        for name, default, unit, text, ok, condition in PARAMETERS:
            value = self.declare_parameter(name, default, ParameterDescriptor(
                description=f'{text} [{unit}]' if unit else text, read_only=True,
                additional_constraints=condition)).value
            if type(value) is not type(default) or not ok(value):
                raise ValueError(f'{condition} failed ({name} = {value!r})')
            self.values[name] = value
        if self.values['left_servo'] == self.values['right_servo']:
            raise ValueError('left_servo and right_servo must differ')
        self.last_command_s = -math.inf  # steady clock of the last elevons
        self.commands = self.heartbeats = self.attitudes = 0
        self._imu = self._servos = self._heartbeat = None
        self.pub_imu = self.create_publisher(Imu, 'imu', RELIABLE_10)
        self.pub_servos = self.create_publisher(px4.ActuatorServos, 'fmu/in/actuator_servos',
                                                RELIABLE_10)
        self.pub_mode = self.create_publisher(px4.OffboardControlMode,
                                              'fmu/in/offboard_control_mode', RELIABLE_10)
        self.create_subscription(px4.VehicleAttitude, 'fmu/out/vehicle_attitude',
                                 self._on_attitude, qos_profile_sensor_data)
        self.create_subscription(JointState, 'elevons', self._on_elevons, RELIABLE_10)
        self.create_timer(1.0 / self.values['offboard_rate_hz'], self._on_heartbeat)
        self.get_logger().info(
            f'in: {self.resolve_topic_name("fmu/out/vehicle_attitude")} (NED/FRD) -> '
            f'{self.resolve_topic_name("imu")} (ENU/FLU); {self.resolve_topic_name("elevons")}'
            f' -> {self.resolve_topic_name("fmu/in/actuator_servos")} (servos '
            f'{self.values["left_servo"]}, {self.values["right_servo"]}, +-1 = '
            f'{self.values["elevon_limit_deg"]:g} deg); '
            f'{self.resolve_topic_name("fmu/in/offboard_control_mode")} direct_actuator at '
            f'{self.values["offboard_rate_hz"]:g} Hz while commands flow')

    def _now_us(self) -> int:
        return self.get_clock().now().nanoseconds // 1000

    def _on_attitude(self, msg) -> None:
        self._imu = px4.vehicle_attitude_to_imu(msg, self.get_clock().now().nanoseconds,
                                                self._imu)
        self.pub_imu.publish(self._imu)
        self.attitudes += 1

    def _on_elevons(self, msg: JointState) -> None:
        try:
            left, right = adapters.joint_state_to_elevons(msg)
            self._servos = px4.servo_setpoints(
                left, right, self.values['elevon_limit_deg'], self._now_us(),
                self.values['left_servo'], self.values['right_servo'], self._servos)
        except (adapters.InvalidCommand, ValueError) as exc:
            self.get_logger().warning(f'command not sent: {exc}', throttle_duration_sec=1.0)
            return
        self.last_command_s = time.monotonic()
        self.pub_servos.publish(self._servos)
        self.commands += 1

    def _on_heartbeat(self) -> None:
        if time.monotonic() - self.last_command_s > self.values['command_timeout_s']:
            return  # no command stream: no offboard (PX4 keeps or takes the surfaces)
        self._heartbeat = px4.offboard_heartbeat(self._now_us(), self._heartbeat)
        self.pub_mode.publish(self._heartbeat)
        self.heartbeats += 1


def main(args=None) -> int:
    """Run the bridge until SIGINT (exit 0); bad start-up parameters: one line, exit 1."""
    return run_node(Px4Bridge, 'px4_bridge', args)


if __name__ == '__main__':
    raise SystemExit(main())

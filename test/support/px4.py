"""A stand-in for PX4 on its ROS 2 interface: the linear plant behind px4_msgs topics.

It does what the px4_bridge relies on PX4 doing, and nothing else:

- publishes ``fmu/out/vehicle_attitude`` (VehicleAttitude, FRD in NED, best effort as
  PX4's uXRCE-DDS client does) from the paper's linear model every sample;
- enters offboard only once the ``fmu/in/offboard_control_mode`` heartbeat (with
  ``direct_actuator``) has run for ``ENGAGE_AFTER_S`` without a gap (PX4 wants the
  stream before it switches to offboard; its examples send 1 s of it first);
- while in offboard, applies the last ``fmu/in/actuator_servos`` as the elevons
  (dD = left - right); outside offboard the surfaces are PX4's: neutral here;
- fails safe like PX4 (COM_OF_LOSS_T = 0.5 s): no heartbeat for
  ``px4.OFFBOARD_TIMEOUT_S`` -> out of offboard (counted), until the stream has run
  for ``ENGAGE_AFTER_S`` again.

Every sample is logged (:attr:`Px4StandIn.log`) for the tests to judge.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
import time

from msg_adapters import px4
import numpy as np
from p15035_autopilot.model.plant import get_model
from rclpy.qos import qos_profile_sensor_data, QoSProfile, ReliabilityPolicy

ENGAGE_AFTER_S = 1.0


@dataclass
class Sample:
    """One plant sample as the stand-in saw it."""

    t_s: float
    roll_deg: float
    offboard: bool
    dD_deg: float
    servos_received: int


class Px4StandIn:
    """The stand-in's entities on ``node`` (spun by the test's executor)."""

    def __init__(self, node, model: str = 'printed', elevon_limit_deg: float = 25.0,
                 heading_deg: float = 30.0):
        self.node = node
        self.model = get_model(model)
        self.x = np.zeros(self.model.n)
        self.limit = elevon_limit_deg
        self.heading_deg = heading_deg  # psi = 0 flies this NED heading
        self.offboard = False
        self.failsafes = 0
        self.stream_since: float | None = None
        self.last_heartbeat = -math.inf
        self.servos = None
        self.servos_received = 0
        self.log: list[Sample] = []
        self.t0 = time.monotonic()
        self.pub = node.create_publisher(px4.VehicleAttitude, 'fmu/out/vehicle_attitude',
                                         qos_profile_sensor_data)
        best_effort = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)
        node.create_subscription(px4.OffboardControlMode, 'fmu/in/offboard_control_mode',
                                 self._on_mode, best_effort)
        node.create_subscription(px4.ActuatorServos, 'fmu/in/actuator_servos',
                                 self._on_servos, best_effort)
        node.create_timer(self.model.tau_s, self._on_sample)

    def _on_mode(self, msg) -> None:
        if not msg.direct_actuator:
            return
        now = time.monotonic()
        if self.stream_since is None:
            self.stream_since = now
        self.last_heartbeat = now

    def _on_servos(self, msg) -> None:
        self.servos = msg
        self.servos_received += 1

    def _supervise(self, now: float) -> None:
        if now - self.last_heartbeat > px4.OFFBOARD_TIMEOUT_S:
            if self.offboard:
                self.failsafes += 1
            self.offboard, self.stream_since = False, None
        elif (not self.offboard and self.stream_since is not None
              and now - self.stream_since >= ENGAGE_AFTER_S):
            self.offboard = True

    def _on_sample(self) -> None:
        """Apply the command that answered the last sample, then publish this one."""
        now = time.monotonic()
        self._supervise(now)
        dD = 0.0
        if self.offboard and self.servos is not None:
            left, right = px4.servo_deflections(self.servos, self.limit)
            dD = left - right
        self.x = self.model.step(self.x, dD)
        roll, psi = (float(v) for v in self.model.output(self.x))
        self.log.append(Sample(now - self.t0, roll, self.offboard, dD, self.servos_received))
        self.pub.publish(px4.attitude_to_vehicle_attitude(
            roll, 0.0, self.heading_deg + psi, int(now * 1e6)))

"""live_view: a Foxglove WebSocket server streaming the loop's topics (foxglove-sdk).

Subscribes roll (``imu``), the references (``roll_reference``,
``reference_model_roll``), the elevons (``elevons``, ``elevon_difference``), the
sliding surface (``sliding_surface``) and ``/diagnostics`` (the ``topics`` parameter;
relative names resolve in the node's namespace) and forwards each message as received:
CDR bytes on a channel with the type's ``ros2msg`` schema, the same topics, types and
encoding as a recording of the :mod:`~p15035_autopilot.nodes.recorder`, so the layout
``config/foxglove_layout.json`` opens both (Foxglove app: Open connection -> Foxglove
WebSocket ``ws://HOST:PORT``; or open the bag's .mcap file). Message times are the node
clock (sim time with ``use_sim_time``).
"""

from __future__ import annotations

import os

import foxglove
from msg_adapters import rosbag2
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy

from .params import declare
from .recorder import subscription_qos
from .spin import EXECUTOR_ENV, run_node


KNOWN_TYPES = {
    'imu': 'sensor_msgs/msg/Imu', 'elevons': 'sensor_msgs/msg/JointState',
    'roll_reference': 'std_msgs/msg/Float64', 'reference_model_roll': 'std_msgs/msg/Float64',
    'elevon_difference': 'std_msgs/msg/Float64', 'sliding_surface': 'std_msgs/msg/Float64',
    'diagnostics': 'diagnostic_msgs/msg/DiagnosticArray',
}
"""Types of the loop's topics (by last name token): subscribed at start, reliable."""
START_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)


class LiveView(Node):
    """Forward ROS topics to a Foxglove WebSocket server."""

    def __init__(self) -> None:
        super().__init__('live_view')
        values = declare(self, 'live_view')
        self.topics = {self.resolve_topic_name(t) for t in values['topics'] if t}
        self.channels: dict[str, foxglove.Channel] = {}
        self.subscribed: dict[str, object] = {}
        self.counts: dict[str, int] = {}
        self.context_fg = foxglove.Context()
        try:
            self.server = foxglove.start_server(
                name=self.get_fully_qualified_name(), host=values['host'],
                port=int(values['port']), context=self.context_fg)
        except Exception as exc:  # noqa: B902 (the SDK raises its own error types)
            raise ValueError(f'cannot serve on {values["host"]}:{values["port"]}: '
                             f'{" ".join(str(exc).split())}') from None
        for topic in sorted(self.topics):  # the loop's own topics at once (no discovery wait)
            known = KNOWN_TYPES.get(topic.rsplit('/', 1)[-1])
            if known:
                self._subscribe(topic, known, [], START_QOS)
        self.create_timer(0.2, self._discover, clock=Clock(clock_type=ClockType.STEADY_TIME))
        clock = 'sim time' if self.get_parameter('use_sim_time').value else 'wall time'
        self.get_logger().info(
            f'Foxglove WebSocket server on ws://{values["host"]}:{self.server.port} streaming '
            f'{", ".join(sorted(self.topics))} (cdr, ros2msg schemas; log time on {clock})')
        self._discover()

    def _discover(self) -> None:
        for topic, types in self.get_topic_names_and_types():
            if topic in self.topics and topic not in self.subscribed and types:
                infos = self.get_publishers_info_by_topic(topic)
                if infos:
                    self._subscribe(topic, types[0], infos)

    def _subscribe(self, topic: str, datatype: str, infos, qos=None) -> None:
        try:
            cls = rosbag2.message_class(datatype)
            schema = foxglove.Schema(name=datatype, encoding='ros2msg',
                                     data=rosbag2.message_definition(datatype).encode())
        except (AttributeError, ImportError, OSError, ValueError) as exc:
            self.get_logger().warning(f'not streaming {topic}: {exc}')
            self.subscribed[topic] = None
            return
        channel = foxglove.Channel(topic, schema=schema, message_encoding='cdr',
                                   context=self.context_fg)
        self.channels[topic] = channel
        self.counts[topic] = 0

        def forward(data: bytes, topic=topic, channel=channel) -> None:
            channel.log(bytes(data), log_time=self.get_clock().now().nanoseconds)
            self.counts[topic] += 1

        offered = [i.qos_profile for i in infos if i.topic_type == datatype]
        self.subscribed[topic] = self.create_subscription(
            cls, topic, forward, qos or subscription_qos(offered, 100), raw=True)

    def destroy_node(self) -> None:
        """Stop the WebSocket server, then destroy the node."""
        self.server.stop()
        super().destroy_node()


def main(args=None) -> int:
    """Serve until SIGINT or SIGTERM (exit 0); a port in use: one line, exit 1."""
    # Subscriptions are made from a timer callback as topics appear: the
    # SingleThreadedExecutor rebuilds its wait set on every spin and so serves them at
    # once (with the events executor a subscription made so was seen to receive nothing).
    os.environ.setdefault(EXECUTOR_ENV, 'single')
    return run_node(LiveView, 'live_view', args)


if __name__ == '__main__':
    raise SystemExit(main())

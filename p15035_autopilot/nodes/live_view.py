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

Publishes ``/diagnostics`` (status ``<fully qualified name>: live view``): the
WebSocket subscriptions of each topic (``subscribers <topic>``, from the server's
subscribe and unsubscribe events) and the messages forwarded, whenever a client
subscribes or unsubscribes, and once a second. The main job's ``--foxglove-wait``
holds step 0 until a client has subscribed to roll and elevons.
"""

from __future__ import annotations

import os
import threading
import time

from diagnostic_msgs.msg import DiagnosticArray
import foxglove
from foxglove.websocket import ServerListener
from msg_adapters import ros as adapters
from msg_adapters import rosbag2
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy

from .params import declare
from .recorder import subscription_qos
from .spin import EXECUTOR_ENV, run_node


KNOWN_TYPES = {
    'imu': 'sensor_msgs/msg/Imu', 'elevons': 'sensor_msgs/msg/JointState',
    'roll_reference': 'std_msgs/msg/Float64',
    'reference_model_roll': 'geometry_msgs/msg/Vector3Stamped',
    'elevon_difference': 'geometry_msgs/msg/Vector3Stamped',
    'sliding_surface': 'geometry_msgs/msg/Vector3Stamped',
    'diagnostics': 'diagnostic_msgs/msg/DiagnosticArray',
}
"""Types of the loop's topics (by last name token): subscribed at start, reliable."""
START_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
DIAGNOSTICS_PERIOD_S = 1.0
EVENT_POLL_S = 0.05
"""How soon a client's subscribe or unsubscribe is reported on /diagnostics [s]."""


class _Subscriptions(ServerListener):
    """WebSocket subscriptions per topic, counted from the server's events (its thread)."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._by_topic: dict[str, set] = {}
        self.changed = threading.Event()

    def on_subscribe(self, client, channel) -> None:
        with self._lock:
            self._by_topic.setdefault(channel.topic, set()).add(client.id)
        self.changed.set()

    def on_unsubscribe(self, client, channel) -> None:
        with self._lock:
            self._by_topic.get(channel.topic, set()).discard(client.id)
        self.changed.set()

    def counts(self) -> dict[str, int]:
        """Return the clients subscribed to each topic."""
        with self._lock:
            return {t: len(c) for t, c in self._by_topic.items()}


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
        self.ws_subscriptions = _Subscriptions()
        self.pub_diag = self.create_publisher(DiagnosticArray, '/diagnostics', 10)
        self._last_diagnostics_ns = 0
        try:
            self.server = foxglove.start_server(
                name=self.get_fully_qualified_name(), host=values['host'],
                port=int(values['port']), context=self.context_fg,
                server_listener=self.ws_subscriptions)
        except Exception as exc:  # noqa: B902 (the SDK raises its own error types)
            raise ValueError(f'cannot serve on {values["host"]}:{values["port"]}: '
                             f'{" ".join(str(exc).split())}') from None
        for topic in sorted(self.topics):  # the loop's own topics at once (no discovery wait)
            known = KNOWN_TYPES.get(topic.rsplit('/', 1)[-1])
            if known:
                self._subscribe(topic, known, [], START_QOS)
        wall = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(0.2, self._discover, clock=wall)
        self.create_timer(EVENT_POLL_S, self._on_diagnostics_timer, clock=wall)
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

    def _on_diagnostics_timer(self) -> None:
        due = time.monotonic_ns() - self._last_diagnostics_ns >= DIAGNOSTICS_PERIOD_S * 1e9
        if self.ws_subscriptions.changed.is_set() or due:
            self._publish_diagnostics()

    def _publish_diagnostics(self) -> None:
        self.ws_subscriptions.changed.clear()
        self._last_diagnostics_ns = time.monotonic_ns()
        subscribers = self.ws_subscriptions.counts()
        values = [('port', self.server.port)]
        for topic in sorted(self.channels):
            values.append((f'subscribers {topic}', subscribers.get(topic, 0)))
            values.append((f'messages {topic}', self.counts.get(topic, 0)))
        fqn = self.get_fully_qualified_name()
        clients = max(subscribers.values(), default=0)
        self.pub_diag.publish(adapters.diagnostic_array(
            self.get_clock().now().nanoseconds, f'{fqn}: live view', fqn, 'OK',
            f'streaming {len(self.channels)} topics on port {self.server.port} '
            f'({clients} WebSocket clients subscribed)', values))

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

"""recorder: record topics to a rosbag2 bag (MCAP storage), as ``ros2 bag record -s mcap``.

Subscribes each topic once a publisher of it is in the graph (every topic, or those of
the ``topics`` parameter), with the QoS rosbag2 picks from the offered ones (reliable
unless a publisher is best effort, transient local only if every publisher is), and
writes the CDR bytes as received into ``<path>/<name>_0.mcap`` with rosbag2's channel
metadata (``offered_qos_profiles``, ``topic_type_hash``); ``metadata.yaml`` is written
at start, every ``CHECKPOINT_PERIOD_S`` and when the node stops (SIGINT, SIGTERM). Each
message reaches the file as it is written, so a recorder killed with SIGKILL loses at
most the one in progress (``p15035 bag-recover DIR`` then makes the bag complete). See
:mod:`msg_adapters.rosbag2` for the format. At log level debug (``--ros-args
--log-level recorder:=debug``) each message received is logged (``received TOPIC #N``)
before it is written: the count a killed recorder had received.

Time: ``log_time`` is this node's clock when a message arrives, so with
``use_sim_time`` (lockstep) the bag's timeline is the simulated time; a ``/clock``
message is logged at the time it carries. ``publish_time`` is the header stamp of
messages that have one.

Publishes ``/diagnostics`` (status ``<fully qualified name>: recorder``): the topics
recorded, with the publishers matched by each subscription and the messages written,
and the latest log time written (``log_time_end_ns``, -1 before the first message),
whenever a subscription matches a publisher, and every ``diagnostics_period_s``. A
runner reads them to know what the bag holds (the main job stops the loop once the
bag has every step).

Stopping: on SIGINT or SIGTERM the bag is finished (MCAP summary, ``metadata.yaml``)
before anything else of the node is torn down.
"""

from __future__ import annotations

import os
import time

from diagnostic_msgs.msg import DiagnosticArray
from msg_adapters import ros as adapters
from msg_adapters import rosbag2
from rclpy.clock import Clock, ClockType
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.logging import LoggingSeverity
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from .params import declare
from .spin import EXECUTOR_ENV, run_node

CLOCK_TYPE = 'rosgraph_msgs/msg/Clock'


CHECKPOINT_PERIOD_S = 0.2
"""metadata.yaml is rewritten this often [s] (the messages reach the disk one by one)."""


def subscription_qos(offered: list, depth: int) -> QoSProfile:
    """Return the QoS rosbag2 subscribes with for the offered (publisher) profiles."""
    reliable = all(p.reliability == ReliabilityPolicy.RELIABLE for p in offered)
    latched = bool(offered) and all(
        p.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in offered)
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=depth,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


class Recorder(Node):
    """Record topics into a rosbag2 bag directory with MCAP storage."""

    def __init__(self) -> None:
        super().__init__('recorder')
        values = declare(self, 'recorder')
        path = str(values['path'])
        if not path:
            raise ValueError('path must name the bag directory to create')
        self.depth = int(values['depth'])
        wanted = [t for t in values['topics'] if t]
        self.wanted = {self.resolve_topic_name(t) for t in wanted} or None
        self.bag = rosbag2.BagWriter(path)  # ValueError if it exists
        self.subscriptions_by_topic: dict = {}
        self._last_diagnostics_ns = 0
        self.diagnostics_period_ns = int(float(values['diagnostics_period_s']) * 1e9)
        self.pub_diag = self.create_publisher(DiagnosticArray, '/diagnostics', 10)
        wall = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(float(values['discovery_period_s']), self._discover, clock=wall)
        self.create_timer(float(values['diagnostics_period_s']), self._on_diagnostics_timer,
                          clock=wall)
        # metadata.yaml follows the bag every CHECKPOINT_PERIOD_S (the messages are on
        # disk as they come: a SIGKILL loses at most one; p15035 bag-recover DIR).
        self.create_timer(CHECKPOINT_PERIOD_S, self.bag.checkpoint, clock=wall)
        clock = 'sim time (/clock)' if self.get_parameter('use_sim_time').value else 'wall time'
        self.get_logger().info(
            f'recording {"every topic" if self.wanted is None else sorted(self.wanted)} '
            f'to {path}/{self.bag.file_name} (rosbag2 v{rosbag2.BAG_VERSION}, mcap, cdr); '
            f'log time on {clock}; subscriptions: depth {self.depth}, reliability and '
            'durability adapted to the publishers')
        self._discover()

    def _discover(self) -> None:
        """Subscribe every wanted topic that has a publisher and is not recorded yet."""
        for topic, types in self.get_topic_names_and_types():
            if topic in self.subscriptions_by_topic or not types:
                continue
            if self.wanted is not None and topic not in self.wanted:
                continue
            infos = self.get_publishers_info_by_topic(topic)
            if infos:
                self._subscribe(topic, types[0], infos)

    def _subscribe(self, topic: str, datatype: str, infos) -> None:
        try:
            cls = rosbag2.message_class(datatype)
        except (AttributeError, ModuleNotFoundError, ValueError) as exc:
            self.get_logger().warning(f'not recording {topic}: type {datatype} unknown ({exc})')
            self.subscriptions_by_topic[topic] = None
            return
        offered = [info.qos_profile for info in infos if info.topic_type == datatype]
        type_hash = next((str(info.topic_type_hash) for info in infos
                          if info.topic_type == datatype), '')
        try:
            record = self.bag.add_topic(topic, datatype,
                                        [rosbag2.qos_dict(q) for q in offered], type_hash)
        except OSError as exc:  # no .msg file for the schema
            self.get_logger().warning(f'not recording {topic}: {exc}')
            self.subscriptions_by_topic[topic] = None
            return
        stamped = bool(rosbag2.stamp_field(cls))
        is_clock = datatype == CLOCK_TYPE
        logger = self.get_logger()
        each = logger.is_enabled_for(LoggingSeverity.DEBUG)  # the count, for a kill test

        def on_message(data: bytes, record=record) -> None:
            now = self.get_clock().now().nanoseconds
            stamp = rosbag2.cdr_stamp_ns(data) if stamped else None
            if stamp is None:
                stamp = now
            elif is_clock:
                now = stamp  # a /clock message is logged at the time it sets
            if each:
                logger.debug(f'received {topic} #{record.count + 1}')
            self.bag.write(record, data, now, stamp)

        self.subscriptions_by_topic[topic] = self.create_subscription(
            cls, topic, on_message, subscription_qos(offered, self.depth), raw=True,
            event_callbacks=SubscriptionEventCallbacks(
                matched=lambda _info: self._publish_diagnostics()))
        self._publish_diagnostics()

    def publishers_matched(self) -> dict[str, int]:
        """Return the publishers matched by each recording subscription, by topic."""
        return {t: s.get_publisher_count() for t, s in self.subscriptions_by_topic.items()
                if s is not None}

    def _on_diagnostics_timer(self) -> None:
        # A period since the last report (a match event may have published one since).
        if time.monotonic_ns() - self._last_diagnostics_ns >= 0.9 * self.diagnostics_period_ns:
            self._publish_diagnostics()

    def _publish_diagnostics(self) -> None:
        self._last_diagnostics_ns = time.monotonic_ns()
        matched = self.publishers_matched()
        end = self.bag.end_ns
        values = [('bag', str(self.bag.path)), ('topics', len(matched)),
                  ('log_time_end_ns', -1 if end is None else end)]
        for topic in sorted(matched):
            values.append((f'publishers {topic}', matched[topic]))
            values.append((f'messages {topic}', self.bag.topics[topic].count
                           if topic in self.bag.topics else 0))
        fqn = self.get_fully_qualified_name()
        self.pub_diag.publish(adapters.diagnostic_array(
            self.get_clock().now().nanoseconds, f'{fqn}: recorder', fqn, 'OK',
            f'recording {len(matched)} topics', values))

    def destroy_node(self) -> None:
        """Finish the bag (MCAP summary, metadata.yaml), then destroy the node."""
        self.bag.close()
        super().destroy_node()


def main(args=None) -> int:
    """Record until SIGINT or SIGTERM (exit 0); a bad path or parameter: one line, exit 1."""
    # Subscriptions are made from a timer callback as topics appear: the
    # SingleThreadedExecutor rebuilds its wait set on every spin and so serves them at
    # once (with the events executor a subscription made so was seen to receive nothing).
    os.environ.setdefault(EXECUTOR_ENV, 'single')
    return run_node(Recorder, 'recorder', args)


if __name__ == '__main__':
    raise SystemExit(main())

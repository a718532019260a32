"""Record ROS 2 topics to MCAP (mcap-ros2-support) and read them back.

Schemas are the ``ros2msg`` concatenated message definitions that rosbag2 writes:
the type's .msg text, then each nested type's text after a separator line and
``MSG: pkg/Type``. The .msg files come from the interface packages' share
directories (installed by the ros-*-msgs wheels or a ROS install).

The recorder subscribes with ``raw=True`` and writes the serialized CDR it receives
as it is, as rosbag2 does: no deserialisation, no conversion, no re-encoding in
Python. That conversion used to cost the main job's runner as much CPU per step as
the controller itself (1.2-1.5 ms per step of 7 messages, on a 2-core machine where
the four processes share the cores; issue 9, part 8). Messages are decoded only when
asked for (:meth:`Recorder.last_message`) or read back (:func:`read_topics`).
"""

from __future__ import annotations

from collections import Counter
from pathlib import Path
import struct
import threading
import time
from typing import Iterator

from mcap.reader import make_reader
from mcap.well_known import MessageEncoding, SchemaEncoding
from mcap.writer import CompressionType, Writer
from mcap_ros2.decoder import DecoderFactory
from msg_adapters.rosbag2 import cdr_stamp_ns, message_class, message_definition, stamp_field
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message

RECORD_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)


def _has_header(cls) -> bool:
    """Tell whether a message type starts with a std_msgs/Header (its stamp leads the CDR)."""
    return stamp_field(cls) == 'header'


class Recorder(Node):
    """Subscribes every topic (known ones at once, others as discovered) into one MCAP file.

    Parameters
    ----------
    path : Path
        MCAP file to write. Until :meth:`close` finishes it, ``PATH.incomplete`` beside
        it says so (a runner killed with SIGKILL leaves that mark); the file reaches the
        disk every 0.2 s (the discovery timer), so a streaming MCAP reader gets all but
        the last moment of such a file.
    topics : dict
        Topics to subscribe at once, name -> type string (``sensor_msgs/msg/Imu``).
    """

    def __init__(self, path: Path, topics: dict[str, str], **node_kwargs) -> None:
        super().__init__('recorder', **node_kwargs)
        self._lock = threading.Lock()
        self._mark = Path(str(path) + '.incomplete')
        self._mark.write_text(f'{path} is being recorded; this file stays if the recording '
                              'was not finished (the runner was killed)\n')
        self._file = Path(path).open('wb')
        self._writer = Writer(self._file, compression=CompressionType.ZSTD)
        self._writer.start(profile='ros2', library='p15035_autopilot recorder (raw CDR)')
        self._schemas: dict[str, int] = {}
        self._types: dict[str, type] = {}
        self.counts: Counter = Counter()
        self.latest: dict[str, bytes] = {}
        self.errors: dict[str, str] = {}
        self._subs = {}
        self._release = {}
        for topic, datatype in topics.items():
            self._subscribe(topic, datatype)
        self.create_timer(0.2, self._discover)

    def _subscribe(self, topic: str, datatype: str) -> None:
        name = topic if topic.startswith('/') else '/' + topic
        if name in self._subs:
            return
        try:
            cls = message_class(datatype)
            schema = self._schemas.get(datatype)
            if schema is None:
                schema = self._writer.register_schema(
                    datatype, SchemaEncoding.ROS2, message_definition(datatype).encode())
        except (ImportError, AttributeError, OSError) as exc:
            self.get_logger().warning(f'not recording {name} ({datatype}): {exc}')
            self._subs[name] = None
            return
        self._schemas[datatype] = schema
        self._types[name] = cls
        with self._lock:
            channel = self._writer.register_channel(name, MessageEncoding.CDR, schema)
        stamped = _has_header(cls)
        self._subs[name] = self.create_subscription(
            cls, name, lambda data, t=name, c=channel, h=stamped: self._write(t, c, h, data),
            RECORD_QOS, raw=True)

    def _discover(self) -> None:
        for topic, types in self.get_topic_names_and_types():
            if topic not in self._subs and types:
                self._subscribe(topic, types[0])
        with self._lock:  # on disk up to now (a SIGKILL loses at most 0.2 s)
            if not self._file.closed:
                self._writer.flush()

    def _write(self, topic: str, channel: int, stamped: bool, data: bytes) -> None:
        now = time.time_ns()
        stamp = cdr_stamp_ns(data) if stamped else None
        with self._lock:
            if self._file.closed:
                return
            try:
                self._writer.add_message(channel, log_time=now,
                                         publish_time=now if stamp is None else stamp,
                                         data=data, sequence=self.counts[topic])
            except (ValueError, TypeError, KeyError, struct.error) as exc:
                self.errors[topic] = str(exc)
                return
            self.counts[topic] += 1
            self.latest[topic] = data

    def count(self, topic: str) -> int:
        """Messages written so far on a topic (full name)."""
        with self._lock:
            return self.counts[topic]

    def last_message(self, topic: str):
        """Return the last message written on a topic (full name, decoded), None before."""
        with self._lock:
            data = self.latest.get(topic)
        return None if data is None else deserialize_message(data, self._types[topic])

    def release(self, topic: str) -> None:
        """Publish one std_msgs/Empty on ``topic``, e.g. plant_sim's ``start_topic``.

        Reliable and transient local: kept for a reader that matches later.
        """
        from rclpy.qos import DurabilityPolicy
        from std_msgs.msg import Empty
        qos = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
        if topic not in self._release:
            self._release[topic] = self.create_publisher(Empty, topic, qos)
        self._release[topic].publish(Empty())

    def publishers_matched(self, topic: str) -> int:
        """Writers matched by this recorder's reader of ``topic`` (0 if not subscribed)."""
        sub = self._subs.get(topic)
        return sub.get_publisher_count() if sub is not None else 0

    def close(self) -> None:
        """Finish the MCAP file (summary, index)."""
        with self._lock:
            if not self._file.closed:
                self._writer.finish()
                self._file.close()
                self._mark.unlink(missing_ok=True)


def read_topics(path: str | Path) -> Iterator[tuple[str, int, object]]:
    """(topic, log time ns, decoded message) of every message, in the order written."""
    with Path(path).open('rb') as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _schema, channel, message, decoded in reader.iter_decoded_messages(
                log_time_order=False):
            yield channel.topic, message.log_time, decoded

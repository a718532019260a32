"""rosbag2's on-disk format: a bag directory with one MCAP file and ``metadata.yaml``.

What ``ros2 bag record -s mcap`` writes (bag format version 9), written here with the
``mcap`` library (the writer under mcap-ros2-support) from the CDR bytes as received,
so no message is re-encoded:

- MCAP header profile ``ros2``; one ``ros2msg`` schema per type (the type's .msg text,
  then each nested type's text after a line of 80 ``=`` and ``MSG: pkg/Type``), only
  for the types that are recorded; channels with ``cdr`` encoding and the metadata
  ``offered_qos_profiles`` (a YAML list, one entry per publisher seen when the topic
  was subscribed) and ``topic_type_hash``; a ``rosbag2`` metadata record holding the
  bag metadata.
- ``log_time`` is the recorder's node clock when the message arrived (sim time when
  the recorder runs with ``use_sim_time``); ``publish_time`` is the message's header
  stamp where it has one (``/clock``: the clock value), else the log time.
- ``metadata.yaml`` beside the MCAP file: topics with message counts, offered QoS, type
  hashes, start time and duration: what ``ros2 bag info`` reads (checked here with
  rosbags' rosbag2 Reader, an independent reader; rosbag2 itself is not on the index).

Durability: the recorder's MCAP file is unchunked (MCAP allows Message records
directly in the data section) and each message is handed to the kernel as it is
written (one ``write`` per message: 12 us per message measured, against 22 us for
zstd chunks, about 6 times the bytes of zstd chunks), so a recorder killed with
SIGKILL leaves every message it wrote on disk, at most the one being written cut
short. The file then lacks its summary and footer, which the normal readers need;
:func:`recover` (``p15035 bag-recover DIR``) reads it record by record up to the cut
and writes a complete, chunked and indexed bag from every message on disk.
:meth:`BagWriter.checkpoint` (the recorder calls it every ``CHECKPOINT_PERIOD_S``)
rewrites metadata.yaml. An unindexed MCAP is read in file order (rosbags refuses one
whose log times go back), so log times never decrease within a bag: a message that
arrives with an earlier node clock than the last one written (a ``/clock`` message is
logged at the time it carries, which the node clock reaches a moment later) is logged
at the last time.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import importlib
from pathlib import Path
import re
import struct
import sys
from typing import Iterable

from mcap.well_known import MessageEncoding, Profile, SchemaEncoding
from mcap.writer import CompressionType, Writer
import yaml

PRIMITIVES = {'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16',
              'int32', 'uint32', 'int64', 'uint64', 'string', 'wstring'}
SEPARATOR = '=' * 80
BAG_VERSION = 9
STORAGE = 'mcap'
INFINITE = (9223372036, 854775807)
"""rmw's infinite duration (sec, nsec), what rosbag2 writes for an unset deadline etc."""

HISTORY = {0: 'system_default', 1: 'keep_last', 2: 'keep_all', 3: 'unknown'}
RELIABILITY = {0: 'system_default', 1: 'reliable', 2: 'best_effort', 3: 'unknown',
               4: 'best_available'}
DURABILITY = {0: 'system_default', 1: 'transient_local', 2: 'volatile', 3: 'unknown',
              4: 'best_available'}
LIVELINESS = {0: 'system_default', 1: 'automatic', 3: 'manual_by_topic', 4: 'unknown',
              5: 'best_available'}


# --- message definitions ------------------------------------------------------------------

def share_dir(package: str) -> Path:
    """Share directory of an installed ROS package (ament index, then sys.prefix)."""
    try:
        from ament_index_python.packages import get_package_share_directory
        return Path(get_package_share_directory(package))
    except (ImportError, KeyError, LookupError, OSError, ValueError):
        path = Path(sys.prefix) / 'share' / package
        if not path.is_dir():
            raise FileNotFoundError(f'no share directory for ROS package {package!r}') from None
        return path


def _msg_text(package: str, name: str) -> str:
    return (share_dir(package) / 'msg' / f'{name}.msg').read_text()


def _dependencies(package: str, text: str) -> list[tuple[str, str]]:
    """(package, name) of the non-primitive field types in a .msg text, in order."""
    deps = []
    for line in text.splitlines():
        line = line.split('#', 1)[0].strip()
        if not line:
            continue
        field_type = re.split(r'[\[<]', line.split()[0])[0]
        if field_type in PRIMITIVES:
            continue  # constants are primitive too
        if '/' in field_type:
            pkg, _, tname = field_type.partition('/')
            tname = tname.split('/')[-1]
        else:
            pkg, tname = (('std_msgs', 'Header') if field_type == 'Header'
                          else (package, field_type))
        deps.append((pkg, tname))
    return deps


def message_definition(datatype: str) -> str:
    """Concatenated ``ros2msg`` definition of e.g. ``sensor_msgs/msg/Imu``."""
    package, _, name = datatype.partition('/msg/')
    text = _msg_text(package, name)
    parts, seen, queue = [text.rstrip('\n')], set(), _dependencies(package, text)
    while queue:
        pkg, tname = queue.pop(0)
        if (pkg, tname) in seen:
            continue
        seen.add((pkg, tname))
        dep_text = _msg_text(pkg, tname)
        parts.append(f'{SEPARATOR}\nMSG: {pkg}/{tname}\n{dep_text.rstrip(chr(10))}')
        queue.extend(_dependencies(pkg, dep_text))
    return '\n'.join(parts) + '\n'


def message_class(datatype: str):
    """Return the Python class of a ROS message type ``pkg/msg/Name`` (ValueError if malformed)."""
    package, sep, name = datatype.partition('/msg/')
    if not sep or not package or not name:
        raise ValueError(f'{datatype!r} is not a message type pkg/msg/Name')
    return getattr(importlib.import_module(f'{package}.msg'), name)


def stamp_field(cls) -> str:
    """Field leading a message type that holds its time: 'header', 'clock' or '' (none)."""
    fields = list(cls.get_fields_and_field_types().items())
    if fields and fields[0] in (('header', 'std_msgs/Header'),
                                ('clock', 'builtin_interfaces/Time')):
        return fields[0][0]
    return ''


def cdr_stamp_ns(data: bytes) -> int | None:
    """Return the leading builtin_interfaces/Time [ns] of a serialized message (None if bad).

    For the types of :func:`stamp_field`: after the 4-byte CDR encapsulation header come
    ``int32 sec`` and ``uint32 nanosec``, so the stamp is read without deserialising.
    """
    if len(data) < 12:
        return None
    endian = '<' if data[1] & 1 else '>'  # CDR_LE (0x0001) or CDR_BE (0x0000)
    sec, nanosec = struct.unpack_from(endian + 'iI', data, 4)
    return sec * 1_000_000_000 + nanosec if sec >= 0 and nanosec < 1_000_000_000 else None


# --- QoS ----------------------------------------------------------------------------------

def _duration(ns: int) -> dict:
    """rosbag2's {sec, nsec} of a duration [ns]; 0 (unset) and infinite as rmw's infinite."""
    if ns <= 0 or ns >= INFINITE[0] * 1_000_000_000:
        return {'sec': INFINITE[0], 'nsec': INFINITE[1]}
    sec, nsec = divmod(int(ns), 1_000_000_000)
    return {'sec': sec, 'nsec': nsec}


def qos_dict(profile) -> dict:
    """Return the rosbag2 (bag version 9) dict of an rclpy QoSProfile."""
    return {
        'history': HISTORY.get(int(profile.history), 'unknown'),
        'depth': int(profile.depth),
        'reliability': RELIABILITY.get(int(profile.reliability), 'unknown'),
        'durability': DURABILITY.get(int(profile.durability), 'unknown'),
        'deadline': _duration(profile.deadline.nanoseconds),
        'lifespan': _duration(profile.lifespan.nanoseconds),
        'liveliness': LIVELINESS.get(int(profile.liveliness), 'unknown'),
        'liveliness_lease_duration': _duration(profile.liveliness_lease_duration.nanoseconds),
        'avoid_ros_namespace_conventions': bool(profile.avoid_ros_namespace_conventions),
    }


def qos_yaml(profiles: Iterable[dict]) -> str:
    """YAML text of a list of QoS dicts (the MCAP channel metadata value)."""
    profiles = list(profiles)
    return yaml.safe_dump(profiles, sort_keys=False).strip() if profiles else ''


# --- the bag ------------------------------------------------------------------------------

@dataclass
class Topic:
    """One recorded topic: name, type, offered QoS dicts, type hash, MCAP channel, count."""

    name: str
    type: str  # noqa: A003 (rosbag2's name for it)
    offered_qos: list = field(default_factory=list)
    type_hash: str = ''
    channel_id: int = 0
    count: int = 0


class BagWriter:
    """Write a rosbag2 bag directory (``<dir>/<dir name>_0.mcap`` + ``metadata.yaml``).

    Parameters
    ----------
    path : str or Path
        Bag directory; must not exist yet (rosbag2 refuses to overwrite a bag too).
    """

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        if self.path.exists():
            raise ValueError(f'bag directory {str(self.path)!r} already exists')
        self.path.mkdir(parents=True)
        self.file_name = f'{self.path.name}_0.mcap'
        self._file = (self.path / self.file_name).open('wb')
        # Unchunked: each message reaches the file as it is written (see the module notes).
        self._writer = Writer(self._file, use_chunking=False)
        self._writer.start(profile=Profile.ROS2, library='p15035_autopilot recorder (mcap)')
        self._schemas: dict[str, int] = {}
        self.topics: dict[str, Topic] = {}
        self.start_ns: int | None = None
        self.end_ns: int | None = None
        self.closed = False
        self.checkpoint()  # metadata.yaml from the start: the folder is a bag at once

    def checkpoint(self) -> None:
        """Update metadata.yaml with what was written so far (the messages are on disk)."""
        if self.closed:
            return
        self._file.flush()
        _write_metadata(self.path, self.metadata(), complete=False)

    def add_topic(self, name: str, datatype: str, offered_qos: list[dict],
                  type_hash: str = '') -> Topic:
        """Register a topic (its schema once per type); return its record."""
        if name in self.topics:
            return self.topics[name]
        schema_id = self._schemas.get(datatype)
        if schema_id is None:
            schema_id = self._writer.register_schema(
                datatype, SchemaEncoding.ROS2, message_definition(datatype).encode())
            self._schemas[datatype] = schema_id
        metadata = {'offered_qos_profiles': qos_yaml(offered_qos)}
        if type_hash:
            metadata['topic_type_hash'] = type_hash
        channel_id = self._writer.register_channel(name, MessageEncoding.CDR, schema_id,
                                                   metadata)
        topic = Topic(name, datatype, list(offered_qos), type_hash, channel_id)
        self.topics[name] = topic
        return topic

    def write(self, topic: Topic, data: bytes, log_time_ns: int, publish_time_ns: int) -> None:
        """Write one serialized (CDR) message of a registered topic, on to the kernel.

        The log time is at least the last one written (see the module notes).
        """
        if self.closed:
            return
        if self.end_ns is not None and log_time_ns < self.end_ns:
            log_time_ns = self.end_ns
        self._writer.add_message(topic.channel_id, log_time=int(log_time_ns), data=bytes(data),
                                 publish_time=int(publish_time_ns), sequence=topic.count)
        self._file.flush()  # one write(2): survives a SIGKILL of this process
        topic.count += 1
        self.start_ns = (log_time_ns if self.start_ns is None
                         else min(self.start_ns, log_time_ns))
        self.end_ns = log_time_ns if self.end_ns is None else max(self.end_ns, log_time_ns)

    def metadata(self) -> dict:
        """Return the ``rosbag2_bagfile_information`` dict of what was written so far."""
        start = self.start_ns or 0
        duration = (self.end_ns - self.start_ns) if self.start_ns is not None else 0
        count = sum(t.count for t in self.topics.values())
        return {
            'version': BAG_VERSION,
            'storage_identifier': STORAGE,
            'duration': {'nanoseconds': duration},
            'starting_time': {'nanoseconds_since_epoch': start},
            'message_count': count,
            'topics_with_message_count': [
                {'topic_metadata': {'name': t.name, 'type': t.type,
                                    'serialization_format': 'cdr',
                                    'offered_qos_profiles': t.offered_qos,
                                    'type_description_hash': t.type_hash},
                 'message_count': t.count}
                for t in self.topics.values()],
            'compression_format': '',
            'compression_mode': '',
            'relative_file_paths': [self.file_name],
            'files': [{'path': self.file_name, 'starting_time': {
                'nanoseconds_since_epoch': start}, 'duration': {'nanoseconds': duration},
                'message_count': count}],
            'custom_data': None,
            'ros_distro': 'p15035_autopilot',
        }

    def close(self) -> None:
        """Finish the MCAP file (with its ``rosbag2`` metadata record), write metadata.yaml."""
        if self.closed:
            return
        self.closed = True
        info = self.metadata()
        text = yaml.safe_dump(info, sort_keys=False)
        self._writer.add_metadata('rosbag2', {'serialized_metadata': text})
        self._writer.finish()
        self._file.close()
        _write_metadata(self.path, info)


def _write_metadata(path: Path, info: dict, complete: bool = True) -> None:
    """Write ``path/metadata.yaml`` through a temporary name (``complete``: bag finished)."""
    from p15035_autopilot.system.files import atomic_write
    info = dict(info)
    if not complete:
        info['custom_data'] = {'p15035_recording': 'in progress or ended without finishing '
                               '(p15035 bag-recover DIR)'}
    atomic_write(path / 'metadata.yaml',
                 yaml.safe_dump({'rosbag2_bagfile_information': info}, sort_keys=False))


def recover(path: str | Path) -> dict:
    """Rebuild the bag directory ``path`` of a recorder that was killed; return counts.

    Reads the MCAP file record by record up to the first incomplete one (a killed
    writer leaves at most the message it was writing cut short), writes a complete,
    chunked MCAP (summary, footer) with the same schemas, channels and messages through
    a temporary name, and a new metadata.yaml. The original file is kept as
    ``NAME.mcap.orig``. A bag that was finished is left as it is.
    """
    from mcap.exceptions import McapError
    from mcap.records import Channel, Footer, Message, Schema
    from mcap.stream_reader import StreamReader
    path = Path(path)
    files = sorted(path.glob('*.mcap'))
    if not path.is_dir() or len(files) != 1:
        raise ValueError(f'{path}: not a bag directory with one .mcap file')
    source = files[0]
    schemas, channels, messages, finished = {}, {}, [], False
    with source.open('rb') as f:
        try:
            for record in StreamReader(f, skip_magic=False, emit_chunks=False).records:
                if isinstance(record, Schema):
                    schemas[record.id] = record
                elif isinstance(record, Channel):
                    channels[record.id] = record
                elif isinstance(record, Message):
                    messages.append(record)
                elif isinstance(record, Footer):
                    finished = True
        except (McapError, EOFError, struct.error, ValueError, OSError):
            pass  # the end of what the killed writer got onto the disk
    if finished:
        return {'recovered': False, 'messages': len(messages), 'file': str(source)}
    tmp = source.with_name('.tmp-' + source.name)
    with tmp.open('wb') as out:
        writer = Writer(out, compression=CompressionType.ZSTD)
        writer.start(profile=Profile.ROS2, library='p15035 bag-recover (mcap)')
        schema_ids = {sid: writer.register_schema(s.name, s.encoding, s.data)
                      for sid, s in schemas.items()}
        channel_ids = {cid: writer.register_channel(c.topic, c.message_encoding,
                                                    schema_ids.get(c.schema_id, 0),
                                                    dict(c.metadata))
                       for cid, c in channels.items()}
        counts: dict[int, int] = {}
        start = end = None
        for m in messages:
            if m.channel_id not in channel_ids:
                continue
            writer.add_message(channel_ids[m.channel_id], log_time=m.log_time, data=m.data,
                               publish_time=m.publish_time, sequence=m.sequence)
            counts[m.channel_id] = counts.get(m.channel_id, 0) + 1
            start = m.log_time if start is None else min(start, m.log_time)
            end = m.log_time if end is None else max(end, m.log_time)
        info = _recovered_info(source.name, channels, schemas, counts, start, end)
        writer.add_metadata('rosbag2', {'serialized_metadata': yaml.safe_dump(info,
                                                                              sort_keys=False)})
        writer.finish()
        out.flush()
        import os
        os.fsync(out.fileno())
    source.replace(source.with_name(source.name + '.orig'))
    tmp.replace(source)
    _write_metadata(path, info)
    return {'recovered': True, 'messages': sum(counts.values()), 'file': str(source),
            'topics': {channels[c].topic: n for c, n in counts.items()}}


def _recovered_info(file_name: str, channels: dict, schemas: dict, counts: dict, start,
                    end) -> dict:
    start = start or 0
    duration = (end - start) if end is not None else 0
    total = sum(counts.values())
    topics = []
    for cid, c in channels.items():
        qos = yaml.safe_load(c.metadata.get('offered_qos_profiles', '[]')) or []
        topics.append({'topic_metadata': {
            'name': c.topic, 'type': schemas[c.schema_id].name if c.schema_id in schemas else '',
            'serialization_format': 'cdr',
            'offered_qos_profiles': qos,
            'type_description_hash': c.metadata.get('topic_type_hash', '')},
            'message_count': counts.get(cid, 0)})
    return {
        'version': BAG_VERSION, 'storage_identifier': STORAGE,
        'duration': {'nanoseconds': duration},
        'starting_time': {'nanoseconds_since_epoch': start},
        'message_count': total, 'topics_with_message_count': topics,
        'compression_format': '', 'compression_mode': '',
        'relative_file_paths': [file_name],
        'files': [{'path': file_name, 'starting_time': {'nanoseconds_since_epoch': start},
                   'duration': {'nanoseconds': duration}, 'message_count': total}],
        'custom_data': {'p15035_recording': 'recovered by p15035 bag-recover'},
        'ros_distro': 'p15035_autopilot'}

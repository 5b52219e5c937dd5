"""Writing a bag: a rosbag2 directory (format 9, MCAP storage) that `ros2 bag`, rosbags and the mcap
tools read, written with the mcap library so that it has what rosbags' writer lacks:

- CRCs on every chunk, the data section and the summary, checked on reading (`reader.check_integrity`);
- compressed chunks (zstd by default, lz4 or none);
- crash safety: chunks are closed and written to the file at least every FLUSH_PERIOD_S of wall
  time and every FLUSH_PERIOD_S of bag time (a lockstep run goes faster than the clock), and
  whenever CHUNK_SIZE is reached, straight to the operating system, so a recorder killed with
  SIGKILL loses at most the last FLUSH_PERIOD_S of the run, whatever its speed; the run's own data
  (scenario, model, phase) is written first, as an MCAP metadata record, so `sma recover` can
  rebuild a bag from what is left;
- each message keeps its publisher's sequence number, so losses can be counted from the bag alone.

metadata.yaml is written on `close()`, as rosbag2 Jazzy writes it.
"""

from __future__ import annotations

import enum
import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml
from mcap.records import Channel, Schema
from mcap.writer import CompressionType, Writer
from rclpy.qos import QoSProfile
from rosbags.rosbag2.metadata import dump_qos_v9

from sma_common.atomic_file import write_atomically
from sma_recording.bag_format import RUN_METADATA, offered_qos, typestore

CHUNK_SIZE = 64 * 1024  # bytes; a chunk also closes every FLUSH_PERIOD_S
FLUSH_PERIOD_S = 0.05
FLUSH_PERIOD_NS = round(FLUSH_PERIOD_S * 1e9)


class Compression(enum.Enum):
    ZSTD = "zstd"
    LZ4 = "lz4"
    NONE = "none"


_MCAP_COMPRESSION = {Compression.ZSTD: CompressionType.ZSTD, Compression.LZ4: CompressionType.LZ4,
                     Compression.NONE: CompressionType.NONE}


@dataclass
class _Topic:
    name: str
    msgtype: str
    qos: list[Any]  # rosbag2 format 9 QoS dictionaries
    type_hash: str
    channel_id: int
    count: int = 0


class BagWriter:
    """Messages into `path`/`path.name`.mcap; `path` must not exist yet."""

    def __init__(self, path: Path, run_data: dict[str, str], compression: Compression = Compression.ZSTD) -> None:
        path.mkdir(parents=True)
        self.path = path
        self.compression = compression
        self._file_name = f"{path.name}.mcap"
        self._stream = (path / self._file_name).open("wb")  # Writer.flush() hands it to the OS
        self._writer = Writer(self._stream, chunk_size=CHUNK_SIZE, compression=_MCAP_COMPRESSION[compression],
                              enable_crcs=True, enable_data_crcs=True)
        self._writer.start(profile="ros2", library="sma-beam-mpc recorder")
        self._writer.add_metadata(RUN_METADATA, dict(run_data))
        self._run_data = dict(run_data)
        self._topics: dict[str, _Topic] = {}
        self._schemas: dict[str, int] = {}
        self._first_ns: int | None = None
        self._last_ns = 0
        self._flushed = time.monotonic()
        self._chunk_first_ns: int | None = None  # bag time of the chunk in progress's first message

    def add_topic(self, topic: str, msgtype: str, qos: QoSProfile) -> str:
        """Register a topic with its type and the QoS its publishers offer; returns its key for `write`."""
        store = typestore()
        if msgtype not in self._schemas:
            definition, _ = store.generate_msgdef(msgtype, ros_version=2)
            self._schemas[msgtype] = self._writer.register_schema(msgtype, "ros2msg", definition.encode())
        profiles = dump_qos_v9([offered_qos(qos)])
        type_hash = store.hash_rihs01(msgtype)
        metadata = {"offered_qos_profiles": yaml.safe_dump(profiles, sort_keys=False), "topic_type_hash": type_hash}
        channel = self._writer.register_channel(topic, "cdr", self._schemas[msgtype], metadata)
        self._topics[topic] = _Topic(topic, msgtype, profiles, type_hash, channel)
        return topic

    def copy_topic(self, schema: Schema, channel: Channel) -> str:
        """Register a topic as another MCAP file has it: its own message definition (which may be
        older than today's), its QoS and type hash; returns its key for `write`."""
        if schema.name not in self._schemas:
            self._schemas[schema.name] = self._writer.register_schema(schema.name, schema.encoding, schema.data)
        profiles = yaml.safe_load(channel.metadata.get("offered_qos_profiles", "[]"))
        type_hash = channel.metadata.get("topic_type_hash", "")
        channel_id = self._writer.register_channel(channel.topic, channel.message_encoding,
                                                   self._schemas[schema.name], dict(channel.metadata))
        self._topics[channel.topic] = _Topic(channel.topic, schema.name, profiles, type_hash, channel_id)
        return channel.topic

    def write(self, topic: str, stamp_ns: int, data: bytes, sequence: int = 0) -> None:
        if self._chunk_first_ns is None:
            self._chunk_first_ns = stamp_ns
        elif stamp_ns - self._chunk_first_ns >= FLUSH_PERIOD_NS:  # the chunk spans its bag time: out with it
            self._flush()
            self._chunk_first_ns = stamp_ns
        entry = self._topics[topic]
        self._writer.add_message(entry.channel_id, log_time=stamp_ns, data=data, publish_time=stamp_ns,
                                 sequence=sequence)
        entry.count += 1
        self._first_ns = stamp_ns if self._first_ns is None else min(self._first_ns, stamp_ns)
        self._last_ns = max(self._last_ns, stamp_ns)

    def flush_if_due(self) -> None:
        """Close the chunk in progress if it is FLUSH_PERIOD_S old (the crash-loss bound)."""
        if time.monotonic() - self._flushed >= FLUSH_PERIOD_S:
            self._flush()
            self._chunk_first_ns = None

    def _flush(self) -> None:
        self._writer.flush()  # type: ignore[no-untyped-call]
        self._flushed = time.monotonic()

    def close(self, custom_data: dict[str, str]) -> None:
        """Finish the MCAP (summary, indexes, CRCs) and write metadata.yaml with `custom_data`.
        The MCAP is on the disk (fsync) before metadata.yaml appears, and metadata.yaml appears
        whole or not at all: a power loss leaves either a finalised bag or one `sma recover` sees
        as unfinished, never an empty or half-written metadata.yaml beside a finished file."""
        self._writer.finish()  # type: ignore[no-untyped-call]
        self._stream.flush()
        os.fsync(self._stream.fileno())
        self._stream.close()
        write_atomically(self.path / "metadata.yaml",
                         yaml.safe_dump(self._metadata({**self._run_data, **custom_data}), sort_keys=False))

    def _metadata(self, custom_data: dict[str, str]) -> dict[str, Any]:
        start = self._first_ns or 0
        duration = max(self._last_ns - start, 0)
        count = sum(t.count for t in self._topics.values())
        return {"rosbag2_bagfile_information": {
            "version": 9,
            "storage_identifier": "mcap",
            "relative_file_paths": [self._file_name],
            "duration": {"nanoseconds": duration},
            "starting_time": {"nanoseconds_since_epoch": start},
            "message_count": count,
            "topics_with_message_count": [
                {"topic_metadata": {"name": t.name, "type": t.msgtype, "serialization_format": "cdr",
                                    "offered_qos_profiles": t.qos, "type_description_hash": t.type_hash},
                 "message_count": t.count} for t in self._topics.values()],
            "compression_format": "",  # the chunks are compressed inside the MCAP file, not the file
            "compression_mode": "",
            "files": [{"path": self._file_name, "starting_time": {"nanoseconds_since_epoch": start},
                       "duration": {"nanoseconds": duration}, "message_count": count}],
            "custom_data": custom_data,
            "ros_distro": "jazzy",
        }}

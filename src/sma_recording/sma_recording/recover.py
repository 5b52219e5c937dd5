"""`sma recover RUN_OR_BAG`: rebuild a bag that its recorder never finalised (killed, power lost).

The recorder's MCAP file is a stream of complete chunks, each written out at least every
FLUSH_PERIOD_S and each with its CRC, after the run's own data (an MCAP metadata record). What a
killed recorder leaves is read chunk by chunk up to the first incomplete or damaged one; a new,
finalised bag is written from it (summary, indexes, metadata.yaml with the counts, which the
publishers' sequence numbers give), and the damaged file is kept beside it as `*.mcap.partial`.
"""

from __future__ import annotations

import json
import shutil
import struct
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import yaml
from mcap.exceptions import McapError
from mcap.records import Channel, DataEnd, Message, Metadata, Schema
from mcap.stream_reader import CRCValidationError, StreamReader
from rosbags.rosbag2 import Reader, ReaderError
from zstandard import ZstdError

from sma_recording.bag_format import PHASES, RECORDER_KEY, RUN_METADATA, TOPIC_TYPES
from sma_recording.errors import BagError
from sma_recording.reader import check_integrity, metadata_disagreements
from sma_recording.writer import BagWriter

RECOVERED_KEY = "sma.recovered"  # custom data of a recovered bag: what was recovered, from what


@dataclass(frozen=True)
class Recovered:
    bag: Path
    messages: int
    last_stamp_ns: int
    partial_file: Path


def bags_of(source: Path) -> list[Path]:
    """The bag directories of a run directory, or `source` itself when it is one. A phase's
    directory without an MCAP file (only a `.partial` one, say) is an error, not skipped."""
    if list(source.glob("*.mcap")):
        return [source]
    bags = [source / phase for phase in PHASES if (source / phase).is_dir()]
    if not bags:
        raise BagError(f"{source}: no MCAP file here nor in {' or '.join(PHASES)}/")
    for bag in bags:
        if not list(bag.glob("*.mcap")):
            held = ", ".join(sorted(path.name for path in bag.iterdir())) or "nothing"
            raise BagError(f"{bag}: no MCAP file to recover (it holds {held})")
    return bags


def needs_recovery(bag: Path) -> bool:
    """Whether `bag` is unfinished or damaged: no readable metadata.yaml naming its MCAP file (an
    empty or truncated one is damage too, as every reader refuses it), or an MCAP whose CRCs fail."""
    try:
        recorded = check_integrity(bag)  # first: a damaged summary can send other readers astray
    except BagError:
        return True
    if not _metadata_readable(bag):
        return True
    return bool(metadata_disagreements(bag, recorded))  # metadata.yaml says otherwise than the MCAP


def _metadata_readable(bag: Path) -> bool:
    """Whether metadata.yaml reads as rosbag2's, whole, naming files that are there (rosbags'
    reader checks it as every reader would)."""
    try:
        with Reader(bag):
            return True
    except (ReaderError, OSError, UnicodeDecodeError, yaml.YAMLError, TypeError, KeyError, ValueError):
        return False


def recover(bag: Path) -> Recovered:
    """Rebuild `bag` from its (single) partial MCAP file."""
    (partial_source,) = sorted(bag.glob("*.mcap"))
    run_data, schemas, channels, messages = _read_complete_records(partial_source)
    if RUN_METADATA not in run_data:
        raise BagError(f"{partial_source}: holds no run data (not written by this recorder, or empty)")
    staging = bag.parent / f".{bag.name}.recovering"
    shutil.rmtree(staging, ignore_errors=True)
    try:
        recovered = _rebuild(bag, staging, partial_source, run_data, schemas, channels, messages)
    finally:
        shutil.rmtree(staging, ignore_errors=True)  # a failed rebuild (a full disk) leaves nothing behind
    return recovered


def _rebuild(bag: Path, staging: Path, partial_source: Path, run_data: dict[str, dict[str, str]],
             schemas: dict[int, Schema], channels: dict[int, Channel], messages: list[Message]) -> Recovered:
    """The finalised bag written in `staging` from the complete records, then moved into `bag`."""
    writer = BagWriter(staging / bag.name, run_data[RUN_METADATA])
    keys = {}
    for channel in channels.values():
        schema = schemas[channel.schema_id]
        if schema.name not in TOPIC_TYPES.values():
            raise BagError(f"{partial_source}: unknown message type {schema.name} on {channel.topic}")
        keys[channel.id] = writer.copy_topic(schema, channel)  # the definitions its messages were written with
    received: Counter[str] = Counter()
    last_sequence: Counter[str] = Counter()
    for message in messages:
        topic = channels[message.channel_id].topic
        writer.write(keys[message.channel_id], message.log_time, message.data, message.sequence)
        received[topic] += 1
        last_sequence[topic] = max(last_sequence[topic], message.sequence)
    counts = {topic: {"received": received[topic], "dropped": max(last_sequence[topic] - received[topic], 0)}
              for topic in sorted(c.topic for c in channels.values())}
    last_stamp = max((m.log_time for m in messages), default=0)
    writer.close({RECORDER_KEY: json.dumps(counts), RECOVERED_KEY: json.dumps(
        {"from": partial_source.name, "messages": len(messages), "last_stamp_ns": last_stamp,
         "note": "what the recorder had not yet written out when it stopped is lost"})})
    partial = partial_source.with_name(partial_source.name + ".partial")
    partial_source.rename(partial)
    for path in (staging / bag.name).iterdir():
        path.replace(bag / path.name)
    return Recovered(bag, len(messages), last_stamp, partial)


def _read_complete_records(path: Path) -> tuple[dict[str, dict[str, str]], dict[int, Schema], dict[int, Channel],
                                                 list[Message]]:
    run_data: dict[str, dict[str, str]] = {}
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    messages: list[Message] = []
    with path.open("rb") as stream:
        try:
            for record in StreamReader(stream, validate_crcs=True).records:
                if isinstance(record, Metadata):
                    run_data[record.name] = dict(record.metadata)
                elif isinstance(record, Schema):
                    schemas[record.id] = record
                elif isinstance(record, Channel):
                    channels[record.id] = record
                elif isinstance(record, Message):
                    messages.append(record)
        except CRCValidationError as error:
            if isinstance(error.record, DataEnd):  # a record outside the chunks (the run's own) is damaged
                raise BagError(f"{path}: the data section fails its CRC, so the run's own record may be "
                               "damaged: not rebuilt from it") from None
        except (McapError, ZstdError, RuntimeError, struct.error, EOFError, UnicodeDecodeError):
            pass  # the end of what was written out whole
    return run_data, schemas, channels, messages

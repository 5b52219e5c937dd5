"""`sma recover RUN_OR_BAG`: rebuild a bag that its recorder never finalised (killed, power lost)
or that was damaged afterwards.

The recorder's MCAP file is a stream of complete chunks, each written out at least every
FLUSH_PERIOD_S and each with its CRC, after the run's own data (an MCAP metadata record). Every
chunk whose CRC passes is kept, before and after any damage (`salvage.py`); a new, finalised bag
is written from them (summary, indexes, metadata.yaml with the counts, which the publishers'
sequence numbers give), the gaps are reported as time ranges, and the damaged file is kept beside
it as `*.mcap.partial`. The run's own record has no CRC of its own: in a file whose data section
fails its CRC it is believed only where metadata.yaml, its second copy, agrees.
"""

from __future__ import annotations

import json
import shutil
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import yaml
from rosbags.rosbag2 import Reader, ReaderError

from sma_recording.bag_format import PHASES, RECORDER_KEY, RUN_METADATA, TOPIC_TYPES
from sma_recording.errors import BagError
from sma_recording.reader import check_integrity, metadata_disagreements
from sma_recording.salvage import Salvage, salvage
from sma_recording.writer import BagWriter

RECOVERED_KEY = "sma.recovered"  # custom data of a recovered bag: what was recovered, from what


@dataclass(frozen=True)
class Recovered:
    bag: Path
    messages: int
    last_stamp_ns: int
    partial_file: Path
    gaps_ns: list[tuple[int, int]]  # (last message before, first after) of each damaged stretch; -1: none
    orphans: int  # messages kept by their chunk whose channel's definition was lost
    magic_restored: bool  # the file's damaged first 8 bytes put right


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
    """Rebuild `bag` from what is intact in its (single) MCAP file."""
    (partial_source,) = sorted(bag.glob("*.mcap"))
    found = salvage(partial_source.read_bytes())
    run_data = found.metadata.get(RUN_METADATA)
    if run_data is None:
        raise BagError(f"{partial_source}: holds no intact run data (not written by this recorder, or damaged there)")
    if found.data_crc_failed and not _second_copy_agrees(bag, run_data):
        raise BagError(f"{partial_source}: the data section fails its CRC and metadata.yaml cannot confirm the run's "
                       "own record: not rebuilt from it")
    staging = bag.parent / f".{bag.name}.recovering"
    shutil.rmtree(staging, ignore_errors=True)
    try:
        recovered = _rebuild(bag, staging, partial_source, run_data, found)
    finally:
        shutil.rmtree(staging, ignore_errors=True)  # a failed rebuild (a full disk) leaves nothing behind
    return recovered


def _second_copy_agrees(bag: Path, run_data: dict[str, str]) -> bool:
    """Whether metadata.yaml, written at the clean close, holds the same run data."""
    try:
        return _metadata_readable(bag) and not metadata_disagreements(bag, run_data)
    except (OSError, yaml.YAMLError, TypeError, KeyError):
        return False


def _rebuild(bag: Path, staging: Path, partial_source: Path, run_data: dict[str, str], found: Salvage) -> Recovered:
    """The finalised bag written in `staging` from the intact records, then moved into `bag`."""
    writer = BagWriter(staging / bag.name, run_data)
    keys = {}
    for channel in found.channels.values():
        schema = found.schemas.get(channel.schema_id)
        if schema is None or schema.name not in TOPIC_TYPES.values():
            raise BagError(f"{partial_source}: no known message definition for {channel.topic}")
        keys[channel.id] = writer.copy_topic(schema, channel)  # the definitions its messages were written with
    received: Counter[str] = Counter()
    last_sequence: Counter[str] = Counter()
    for message in found.messages:
        topic = found.channels[message.channel_id].topic
        writer.write(keys[message.channel_id], message.log_time, message.data, message.sequence)
        received[topic] += 1
        last_sequence[topic] = max(last_sequence[topic], message.sequence)
    counts = {topic: {"received": received[topic], "dropped": max(last_sequence[topic] - received[topic], 0)}
              for topic in sorted(c.topic for c in found.channels.values())}
    last_stamp = max((m.log_time for m in found.messages), default=0)
    gaps = found.gap_times_ns()
    writer.close({RECORDER_KEY: json.dumps(counts), RECOVERED_KEY: json.dumps(
        {"from": partial_source.name, "messages": len(found.messages), "last_stamp_ns": last_stamp,
         "chunks": found.chunks, "gaps_ns": gaps, "orphans": found.orphans, "magic_restored": found.magic_restored,
         "note": "what the recorder had not yet written out, and each damaged stretch, is lost"})})
    partial = partial_source.with_name(partial_source.name + ".partial")
    partial_source.rename(partial)
    for path in (staging / bag.name).iterdir():
        path.replace(bag / path.name)
    return Recovered(bag, len(found.messages), last_stamp, partial, gaps, found.orphans, found.magic_restored)

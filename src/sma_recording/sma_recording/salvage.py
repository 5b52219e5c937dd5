"""What is intact in a damaged or unfinished MCAP file: every chunk whose CRC passes, before and
after any damage, and the records outside the chunks that parse.

The file is walked record by record. Where a record does not parse (a zeroed block, a cut-off
tail, a length field gone wrong) or a chunk fails its CRC, the walk scans forward byte by byte to
the next chunk that is whole and passes its CRC, and goes on from there; each skipped stretch is a
gap. Channels and schemas lost with a damaged chunk are taken from the summary section when the
file has one. A damaged magic (the 8 bytes every MCAP file starts with) in front of an intact
header record is restored, so that the run's own record after it and the data section's CRC are
read as written. Nothing is believed that a CRC says is damaged.
"""

from __future__ import annotations

import io
import struct
import zlib
from dataclasses import dataclass, field
from typing import Any

import zstandard
from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.opcode import Opcode
from mcap.records import Channel, Chunk, DataEnd, Message, Metadata, Schema
from mcap.stream_reader import breakup_chunk
from mcap.writer import MCAP0_MAGIC as MAGIC

RECORD_HEADER = 9  # opcode (1 byte) and content length (8 bytes)
COMPRESSIONS = ("", "zstd", "lz4")
LARGEST_CHUNK = 64 * 2**20  # bytes, uncompressed: a length beyond is damage, not a chunk to allocate
# A chunk's content: start and end times, uncompressed size (8 bytes each), its CRC and the length
# of its compression's name (4 bytes each), then the name.
CHUNK_NAME_AT = 8 + 8 + 8 + 4
# Records the walk steps over: indexes and statistics say nothing the chunks do not.
RECORDS: dict[int, Any] = {Opcode.SCHEMA: Schema, Opcode.CHANNEL: Channel, Opcode.METADATA: Metadata}
SKIPPED = frozenset({Opcode.HEADER, Opcode.MESSAGE_INDEX, Opcode.CHUNK_INDEX, Opcode.STATISTICS,
                     Opcode.METADATA_INDEX, Opcode.SUMMARY_OFFSET, Opcode.ATTACHMENT, Opcode.ATTACHMENT_INDEX})


@dataclass
class Salvage:
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)  # metadata records by name
    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    messages: list[Message] = field(default_factory=list)
    positions: list[int] = field(default_factory=list)  # where in the file each message's chunk was
    gaps: list[tuple[int, int]] = field(default_factory=list)  # skipped byte ranges [start, end)
    chunks: int = 0  # whole chunks kept
    data_crc_failed: bool = False  # the data section's CRC (a finalised file's) does not match
    orphans: int = 0  # messages of a channel whose definition was lost
    magic_restored: bool = False  # the file's first 8 bytes were damaged, its header record after them intact

    def gap_times_ns(self) -> list[tuple[int, int]]:
        """Each gap as (the last message time before it, the first after it) [ns]; an end not
        known (nothing before, or nothing after) is -1."""
        ranges = []
        for start, _end in self.gaps:
            before = [m.log_time for m, at in zip(self.messages, self.positions, strict=True) if at < start]
            after = [m.log_time for m, at in zip(self.messages, self.positions, strict=True) if at >= start]
            ranges.append((max(before, default=-1), min(after, default=-1)))
        return ranges


def salvage(data: bytes) -> Salvage:
    found = Salvage()
    if not data.startswith(MAGIC) and len(data) > len(MAGIC) and data[len(MAGIC)] == Opcode.HEADER:
        data = MAGIC + data[len(MAGIC):]
        found.magic_restored = True
    position = len(MAGIC) if data.startswith(MAGIC) else _next_chunk(data, 0)
    if position != len(MAGIC):
        found.gaps.append((0, position))
    in_summary = False
    while position + RECORD_HEADER <= len(data):
        opcode, length = struct.unpack_from("<BQ", data, position)
        end = position + RECORD_HEADER + length
        content = data[position + RECORD_HEADER:end] if end <= len(data) else None
        if opcode == Opcode.FOOTER:
            break
        kept = content is not None and _keep(found, opcode, content, data, position, in_summary)
        if not kept:
            resume = _next_chunk(data, position + 1)
            found.gaps.append((position, resume))
            position = resume
            continue
        in_summary = in_summary or opcode == Opcode.DATA_END
        position = end
    known = set(found.channels)
    defined = [(m, at) for m, at in zip(found.messages, found.positions, strict=True) if m.channel_id in known]
    found.orphans = len(found.messages) - len(defined)
    found.messages, found.positions = [m for m, _ in defined], [at for _, at in defined]
    return found


def _keep(found: Salvage, opcode: int, content: bytes, data: bytes, position: int, in_summary: bool) -> bool:
    """Take one record's content into `found`; False when it is damaged."""
    try:
        if opcode == Opcode.CHUNK:
            return not in_summary and _keep_chunk(found, content, position)
        if opcode == Opcode.DATA_END:
            crc = DataEnd.read(ReadDataStream(io.BytesIO(content))).data_section_crc
            found.data_crc_failed = bool(crc) and zlib.crc32(data[:position]) != crc
            return True
        record = RECORDS.get(opcode)
        if record is None:
            return opcode in SKIPPED
        parsed = record.read(ReadDataStream(io.BytesIO(content)))
        _add(found, parsed, position)
        return True
    except (struct.error, EOFError, UnicodeDecodeError, ValueError):
        return False


def _keep_chunk(found: Salvage, content: bytes, position: int) -> bool:
    records = _chunk_records(content)
    if records is None:
        return False
    for record in records:
        _add(found, record, position)
    found.chunks += 1
    return True


def _chunk_records(content: bytes) -> list[Any] | None:
    """The records of a chunk, or None unless it parses, decompresses and passes its CRC."""
    try:
        (name_length,) = struct.unpack_from("<I", content, CHUNK_NAME_AT)
        name = content[CHUNK_NAME_AT + 4:CHUNK_NAME_AT + 4 + name_length]
        (uncompressed_size,) = struct.unpack_from("<Q", content, 16)
        if name_length > 4 or name.decode() not in COMPRESSIONS or uncompressed_size > LARGEST_CHUNK:
            return None  # not a chunk's header: checked before anything is copied or allocated
        chunk = Chunk.read(ReadDataStream(io.BytesIO(content)))
        return list(breakup_chunk(chunk, validate_crc=True))  # decompressed and checked against its CRC
    except (McapError, struct.error, EOFError, UnicodeDecodeError, ValueError, zstandard.ZstdError, RuntimeError,
            MemoryError):
        return None


def _add(found: Salvage, record: Any, position: int) -> None:
    if isinstance(record, Metadata):
        found.metadata.setdefault(record.name, dict(record.metadata))  # the first: the one written at the start
    elif isinstance(record, Schema):
        found.schemas.setdefault(record.id, record)
    elif isinstance(record, Channel):
        found.channels.setdefault(record.id, record)
    elif isinstance(record, Message):
        found.messages.append(record)
        found.positions.append(position)


def _next_chunk(data: bytes, start: int) -> int:
    """The offset of the next whole chunk that passes its CRC at or after `start`, else the end."""
    position = data.find(bytes([Opcode.CHUNK]), start)
    while position != -1 and position + RECORD_HEADER + CHUNK_NAME_AT + 4 <= len(data):
        (length,) = struct.unpack_from("<Q", data, position + 1)
        end = position + RECORD_HEADER + length
        header = data[position + RECORD_HEADER:position + RECORD_HEADER + CHUNK_NAME_AT + 8]
        if end <= len(data) and _chunk_header_plausible(header) \
                and _chunk_records(data[position + RECORD_HEADER:end]) is not None:
            return position
        position = data.find(bytes([Opcode.CHUNK]), position + 1)
    return len(data)


def _chunk_header_plausible(header: bytes) -> bool:
    """Whether these bytes can begin a chunk's content (its compression's name is one we know)."""
    (name_length,) = struct.unpack_from("<I", header, CHUNK_NAME_AT)
    return name_length <= 4 and header[CHUNK_NAME_AT + 4:CHUNK_NAME_AT + 4 + name_length] in (b"", b"zstd", b"lz4")

"""The bridge's wire protocol with a rig (version 2): fixed-layout frames, little endian, each
ending in a message authentication code (docs/rig.md).

The bridge opens a session with a `Hello` (its fresh nonce); the rig answers an `Ack` (the
bridge's nonce, its own, and its watchdog), and both derive the session id from the two nonces.
From then on the rig sends a `SampleFrame` every sample period and the bridge answers with a
`CommandFrame`, each carrying the session id and, last, `MAC_BYTES` of HMAC-SHA256 over all the
bytes before it, keyed by the rig's pre-shared key. Over UDP each frame is one datagram; over a
serial line each is wrapped as SYNC, length, payload, CRC-32 (`encode_serial` / `SerialDecoder`).
Decoding never trusts the bytes: a wrong length, magic, version, MAC, flags or a non-finite
channel is a `FrameError` naming the fault, and a stream decoder resynchronises on the next SYNC.
Which session a frame belongs to and whether its sequence is new are the session's to judge
(`session.py`).
"""

from __future__ import annotations

import functools
import hashlib
import hmac
import math
import struct
import zlib
from dataclasses import dataclass
from typing import Any

VERSION = 2
SAMPLE_MAGIC, COMMAND_MAGIC, HELLO_MAGIC, ACK_MAGIC = b"SMAS", b"SMAC", b"SMAH", b"SMAA"
FLAG_TEMPERATURE = 0x01  # the sample's temperature channel is wired
FLAG_POWER = 0x02  # the sample's power channel (a power transducer) is wired
FLAG_WATCHDOG = 0x04  # the rig's own watchdog holds its output at 0 V (no valid command came in time)
SAMPLE_FLAGS = FLAG_TEMPERATURE | FLAG_POWER | FLAG_WATCHDOG
# 8 bytes of HMAC-SHA256: a forger must guess 64 bits per frame the peer reads, and a 1 kHz serial
# rig's samples must still fit a 921,600 baud line with room (79 of 92 kB/s with the framing).
MAC_BYTES = 8
NONCE_BYTES = 16
_SHA256_BLOCK = 64
_SAMPLE = struct.Struct(f"<4sBBHIIqddddd{MAC_BYTES}s")  # 72 bytes
_COMMAND = struct.Struct(f"<4sBBHIIId{MAC_BYTES}s")  # 36 bytes
_HELLO = struct.Struct(f"<4sBBHI{NONCE_BYTES}s{MAC_BYTES}s")  # 36 bytes
_ACK = struct.Struct(f"<4sBBHI{NONCE_BYTES}s{NONCE_BYTES}sI{MAC_BYTES}s")  # 56 bytes
SAMPLE_BYTES, COMMAND_BYTES, HELLO_BYTES, ACK_BYTES = _SAMPLE.size, _COMMAND.size, _HELLO.size, _ACK.size
SEQUENCE_MODULO = 2**32

SERIAL_SYNC = b"\xa5\x5a"
_SERIAL_CRC = struct.Struct("<I")
_SERIAL_OVERHEAD = len(SERIAL_SYNC) + 1 + _SERIAL_CRC.size


class FrameError(ValueError):
    """A frame that is not one: `reason` is the counter it is counted under."""

    def __init__(self, reason: str, detail: str) -> None:
        super().__init__(f"{reason}: {detail}")
        self.reason = reason


def mac(key: bytes, body: bytes) -> bytes:
    """The frame's authentication code: HMAC-SHA256 of `body` under `key` (RFC 2104), truncated.
    The key's two padded blocks are hashed once per key (`_keyed`), not once per frame: less than
    half the cost a frame (docs/performance.md, "The rig link")."""
    inner_start, outer_start = _keyed(key)
    inner = inner_start.copy()
    inner.update(body)
    outer = outer_start.copy()
    outer.update(inner.digest())
    return outer.digest()[:MAC_BYTES]


@functools.lru_cache(maxsize=8)
def _keyed(key: bytes) -> tuple[hashlib._Hash, hashlib._Hash]:
    """SHA-256 after the key's inner and outer pad blocks (HMAC's first compression of each)."""
    block = (hashlib.sha256(key).digest() if len(key) > _SHA256_BLOCK else key).ljust(_SHA256_BLOCK, b"\0")
    return (hashlib.sha256(bytes(b ^ 0x36 for b in block)), hashlib.sha256(bytes(b ^ 0x5C for b in block)))


def magic_of(data: bytes) -> bytes:
    return bytes(data[:4])


@dataclass(frozen=True)
class SampleFrame:
    """One sample of the rig's raw channels, in the DAQ's volts."""

    sequence: int
    device_time_ns: int  # when it was sampled, on the rig's own clock
    laser_v: float  # the tip's laser triangulation sensor
    voltage_monitor_v: float  # the amplifier's output voltage monitor
    current_monitor_v: float  # the amplifier's current monitor
    temperature_v: float | None  # a temperature channel, where the rig has one
    power_v: float | None = None  # a power transducer's channel, where the rig has one
    watchdog: bool = False  # the rig's watchdog holds 0 V: no valid command came within its timeout

    def encode(self, session: int, key: bytes) -> bytes:
        flags = ((0 if self.temperature_v is None else FLAG_TEMPERATURE) | (0 if self.power_v is None else FLAG_POWER)
                 | (FLAG_WATCHDOG if self.watchdog else 0))
        return _seal(_SAMPLE, key, SAMPLE_MAGIC, flags, session, self.sequence % SEQUENCE_MODULO,
                     self.device_time_ns, self.laser_v, self.voltage_monitor_v, self.current_monitor_v,
                     self.temperature_v or 0.0, self.power_v or 0.0)

    @classmethod
    def decode(cls, data: bytes, key: bytes) -> tuple[int, SampleFrame]:
        """(session id, frame) of an authentic sample frame."""
        flags, session, fields = _open(_SAMPLE, SAMPLE_MAGIC, data, key)
        if flags & ~SAMPLE_FLAGS:
            raise FrameError("flags", f"unknown flags 0x{flags:02x}")
        sequence, time_ns, laser, voltage, current, temperature, power = fields
        optional = (temperature if flags & FLAG_TEMPERATURE else None, power if flags & FLAG_POWER else None)
        used = [laser, voltage, current, *(value for value in optional if value is not None)]
        if not all(math.isfinite(value) for value in used):
            raise FrameError("non_finite", f"a channel is not finite: {used}")
        return session, cls(sequence, time_ns, laser, voltage, current, *optional, bool(flags & FLAG_WATCHDOG))


@dataclass(frozen=True)
class CommandFrame:
    """The amplifier input to hold from now on, and the sample it answers."""

    sequence: int  # the bridge's own count of commands sent in this session
    answers: int  # the sequence of the sample this command answers
    output_v: float  # the DAQ's analog output (amplifier input) [V]

    def encode(self, session: int, key: bytes) -> bytes:
        return _seal(_COMMAND, key, COMMAND_MAGIC, 0, session, self.sequence % SEQUENCE_MODULO,
                     self.answers % SEQUENCE_MODULO, self.output_v)

    @classmethod
    def decode(cls, data: bytes, key: bytes) -> tuple[int, CommandFrame]:
        """(session id, frame) of an authentic command frame."""
        flags, session, (sequence, answers, output) = _open(_COMMAND, COMMAND_MAGIC, data, key)
        if flags:
            raise FrameError("flags", f"unknown flags 0x{flags:02x}")
        if not math.isfinite(output):
            raise FrameError("non_finite", f"output {output}")
        return session, cls(sequence, answers, output)


@dataclass(frozen=True)
class Hello:
    """The bridge asks for a new session."""

    bridge_nonce: bytes

    def encode(self, key: bytes) -> bytes:
        return _seal(_HELLO, key, HELLO_MAGIC, 0, 0, self.bridge_nonce)

    @classmethod
    def decode(cls, data: bytes, key: bytes) -> Hello:
        _flags, _session, (nonce,) = _open(_HELLO, HELLO_MAGIC, data, key)
        return cls(nonce)


@dataclass(frozen=True)
class Ack:
    """The rig's answer to a Hello: the session is `session`, and its watchdog's timeout."""

    session: int
    bridge_nonce: bytes
    rig_nonce: bytes
    watchdog_us: int

    def encode(self, key: bytes) -> bytes:
        return _seal(_ACK, key, ACK_MAGIC, 0, self.session, self.bridge_nonce, self.rig_nonce, self.watchdog_us)

    @classmethod
    def decode(cls, data: bytes, key: bytes) -> Ack:
        _flags, session, (bridge_nonce, rig_nonce, watchdog_us) = _open(_ACK, ACK_MAGIC, data, key)
        return cls(session, bridge_nonce, rig_nonce, watchdog_us)


def _seal(layout: struct.Struct, key: bytes, magic: bytes, flags: int, session: int, *fields: Any) -> bytes:
    body = layout.pack(magic, VERSION, flags, 0, session, *fields, bytes(MAC_BYTES))[:-MAC_BYTES]
    return body + mac(key, body)


def _open(layout: struct.Struct, magic: bytes, data: bytes, key: bytes) -> tuple[int, int, tuple[Any, ...]]:
    """(flags, session, the fields between session and MAC) of a frame whose MAC holds."""
    if len(data) != layout.size:
        raise FrameError("length", f"{len(data)} bytes, a frame has {layout.size}")
    fields = layout.unpack(data)
    if fields[0] != magic:
        raise FrameError("magic", f"{fields[0]!r}, expected {magic!r}")
    if fields[1] != VERSION:
        raise FrameError("version", f"version {fields[1]}, this bridge speaks {VERSION}")
    if not hmac.compare_digest(fields[-1], mac(key, data[:-MAC_BYTES])):
        raise FrameError("mac", "the authentication code does not match (another key, or forged)")
    return fields[2], fields[4], fields[5:-1]


def sequence_after(newer: int, older: int) -> bool:
    """Whether sequence `newer` comes after `older`, across the 32-bit wrap (serial-number
    arithmetic: up to half the range ahead counts as after)."""
    return 0 < (newer - older) % SEQUENCE_MODULO < SEQUENCE_MODULO // 2


def encode_serial(payload: bytes) -> bytes:
    """SYNC (2 bytes), payload length (1), payload, CRC-32 of length and payload (4, little endian)."""
    body = bytes([len(payload)]) + payload
    return SERIAL_SYNC + body + _SERIAL_CRC.pack(zlib.crc32(body))


class SerialDecoder:
    """Frames out of a byte stream: whole payloads whose CRC holds; everything else is counted in
    `errors` (by reason) and skipped up to the next SYNC."""

    def __init__(self, payload_sizes: tuple[int, ...]) -> None:
        self._sizes = payload_sizes
        self._buffer = bytearray()
        self.errors: dict[str, int] = {}

    def feed(self, data: bytes) -> list[bytes]:
        self._buffer += data
        payloads: list[bytes] = []
        while True:
            start = self._buffer.find(SERIAL_SYNC)
            if start < 0:  # keep a last byte that may begin a SYNC
                self._count_if("garbage", len(self._buffer) > 1)
                del self._buffer[:max(len(self._buffer) - 1, 0)]
                return payloads
            self._count_if("garbage", start > 0)
            del self._buffer[:start]
            if len(self._buffer) < len(SERIAL_SYNC) + 1:
                return payloads
            size = self._buffer[len(SERIAL_SYNC)]
            if size not in self._sizes:
                self._skip("length")
                continue
            end = size + _SERIAL_OVERHEAD
            if len(self._buffer) < end:
                return payloads
            body = bytes(self._buffer[len(SERIAL_SYNC):end - _SERIAL_CRC.size])
            (crc,) = _SERIAL_CRC.unpack_from(self._buffer, end - _SERIAL_CRC.size)
            if crc != zlib.crc32(body):
                self._skip("checksum")
                continue
            payloads.append(body[1:])
            del self._buffer[:end]

    def _skip(self, reason: str) -> None:
        self._count_if(reason, True)
        del self._buffer[:1]  # past this SYNC: the next one may begin a good frame

    def _count_if(self, reason: str, happened: bool) -> None:
        if happened:
            self.errors[reason] = self.errors.get(reason, 0) + 1

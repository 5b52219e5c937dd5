"""The bridge's wire protocol with a rig: fixed-layout frames, little endian (see the README).

A rig sends a `SampleFrame` every sample period; the bridge answers with a `CommandFrame`. Over UDP
each frame is one datagram; over a serial line each is wrapped as SYNC, length, payload, CRC-32
(`encode_serial` / `SerialDecoder`). Decoding never trusts the bytes: a wrong length, magic,
version, checksum or a non-finite channel is a `FrameError` naming the fault, and a stream decoder
resynchronises on the next SYNC.
"""

from __future__ import annotations

import math
import struct
import zlib
from dataclasses import dataclass
from typing import Any

VERSION = 1
SAMPLE_MAGIC, COMMAND_MAGIC = b"SMAS", b"SMAC"
FLAG_TEMPERATURE = 0x01  # the sample's temperature channel is wired
FLAG_POWER = 0x02  # the sample's power channel (a power transducer) is wired
_SAMPLE = struct.Struct("<4sBBHIqddddd")  # 60 bytes
_COMMAND = struct.Struct("<4sBBHIId")  # 24 bytes
SAMPLE_BYTES, COMMAND_BYTES = _SAMPLE.size, _COMMAND.size
SEQUENCE_MODULO = 2**32

SERIAL_SYNC = b"\xa5\x5a"
_SERIAL_CRC = struct.Struct("<I")
_SERIAL_OVERHEAD = len(SERIAL_SYNC) + 1 + _SERIAL_CRC.size


class FrameError(ValueError):
    """A frame that is not one: `reason` is the counter it is counted under."""

    def __init__(self, reason: str, detail: str) -> None:
        super().__init__(f"{reason}: {detail}")
        self.reason = reason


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

    def encode(self) -> bytes:
        flags = (0 if self.temperature_v is None else FLAG_TEMPERATURE) | (0 if self.power_v is None else FLAG_POWER)
        return _SAMPLE.pack(SAMPLE_MAGIC, VERSION, flags, 0, self.sequence % SEQUENCE_MODULO, self.device_time_ns,
                            self.laser_v, self.voltage_monitor_v, self.current_monitor_v, self.temperature_v or 0.0,
                            self.power_v or 0.0)

    @classmethod
    def decode(cls, data: bytes) -> SampleFrame:
        flags, sequence, time_ns, channels = _unpack(_SAMPLE, SAMPLE_MAGIC, data)
        if flags & ~(FLAG_TEMPERATURE | FLAG_POWER):
            raise FrameError("flags", f"unknown flags 0x{flags:02x}")
        laser, voltage, current, temperature, power = channels
        optional = (temperature if flags & FLAG_TEMPERATURE else None, power if flags & FLAG_POWER else None)
        used = [laser, voltage, current, *(value for value in optional if value is not None)]
        if not all(math.isfinite(value) for value in used):
            raise FrameError("non_finite", f"a channel is not finite: {used}")
        return cls(sequence, time_ns, laser, voltage, current, *optional)


@dataclass(frozen=True)
class CommandFrame:
    """The amplifier input to hold from now on, and the sample it answers."""

    sequence: int  # the bridge's own count of commands sent
    answers: int  # the sequence of the sample this command answers
    output_v: float  # the DAQ's analog output (amplifier input) [V]

    def encode(self) -> bytes:
        return _COMMAND.pack(COMMAND_MAGIC, VERSION, 0, 0, self.sequence % SEQUENCE_MODULO,
                             self.answers % SEQUENCE_MODULO, self.output_v)

    @classmethod
    def decode(cls, data: bytes) -> CommandFrame:
        flags, sequence, answers, (output,) = _unpack(_COMMAND, COMMAND_MAGIC, data)
        if flags:
            raise FrameError("flags", f"unknown flags 0x{flags:02x}")
        if not math.isfinite(output):
            raise FrameError("non_finite", f"output {output}")
        return cls(sequence, answers, output)


def _unpack(layout: struct.Struct, magic: bytes, data: bytes) -> tuple[int, int, int, tuple[Any, ...]]:
    """(flags, the two integer fields after the header, the floats) of a checked frame."""
    if len(data) != layout.size:
        raise FrameError("length", f"{len(data)} bytes, a frame has {layout.size}")
    fields = layout.unpack(data)
    if fields[0] != magic:
        raise FrameError("magic", f"{fields[0]!r}, expected {magic!r}")
    if fields[1] != VERSION:
        raise FrameError("version", f"version {fields[1]}, this bridge speaks {VERSION}")
    return fields[2], fields[4], fields[5], fields[6:]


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

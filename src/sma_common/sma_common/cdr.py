"""The stamp and first value of a sensor message, read straight from its serialized (CDR) bytes.

The controller's sensor messages (TipDeflection, WirePower, sensor_msgs/Temperature) all begin
with a std_msgs/Header followed by the float64 the controller uses. Under a flood, the cost of
building a Python message from every sample decides whether the controller keeps up: about 38 µs
of CPU per message with the message, 22 µs with the bytes (one process flooded at 20 k/s on the
2-core machine). So the MPC takes the bytes and reads the three fields with struct, checking every
length against the buffer. Any deviation (short, truncated string, unknown encoding, nanoseconds
out of range) is malformed: the reading is dropped and counted, never used.

Encodings read: plain CDR (XCDR1), little and big endian, which every Jazzy middleware sends for
these types. XCDR2 is refused as malformed.
"""

from __future__ import annotations

import struct

ENCAPSULATION_BYTES = 4  # representation identifier (2, big endian) and options (2)
_CDR_BIG_ENDIAN, _CDR_LITTLE_ENDIAN = 0x0000, 0x0001
_MAX_NANOSEC = 999_999_999
_FIELDS = {_CDR_LITTLE_ENDIAN: (struct.Struct("<iII"), struct.Struct("<d")),
           _CDR_BIG_ENDIAN: (struct.Struct(">iII"), struct.Struct(">d"))}


def stamped_value(data: bytes) -> tuple[int, int, float] | None:
    """(header.stamp.sec, header.stamp.nanosec, the float64 after the header), or None when `data`
    is not a well-formed plain-CDR message of that shape."""
    if len(data) < ENCAPSULATION_BYTES + 12:
        return None
    fields = _FIELDS.get(int.from_bytes(data[:2], "big"))
    if fields is None:
        return None
    header, value = fields
    sec, nanosec, frame_id_length = header.unpack_from(data, ENCAPSULATION_BYTES)
    # The float64 after the frame_id string, aligned to 8 bytes from the end of the encapsulation.
    offset = (12 + frame_id_length + 7) & ~7
    if nanosec > _MAX_NANOSEC or ENCAPSULATION_BYTES + offset + 8 > len(data):
        return None
    return sec, nanosec, value.unpack_from(data, ENCAPSULATION_BYTES + offset)[0]

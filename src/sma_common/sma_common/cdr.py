"""Our messages as serialized (CDR) bytes: the stamp and first value of a sensor message read
straight from them, and whole messages written as them for `publish(bytes)`.

The controller's sensor messages (TipDeflection, WirePower, sensor_msgs/Temperature) all begin
with a std_msgs/Header followed by the float64 the controller uses. Under a flood, the cost of
building a Python message from every sample decides whether the controller keeps up, and reading
the bytes costs about half (docs/performance.md, "Messages and bytes"). So the MPC takes the bytes
and reads the three fields with struct, checking every length against the buffer. Any deviation
(short, truncated string, unknown encoding, nanoseconds out of range) is malformed: the reading is
dropped and counted, never used.

Encodings read: plain CDR (XCDR1), little and big endian, which every Jazzy middleware sends for
these types. XCDR2 is refused as malformed.

Publishing works the same way round. rclpy's `publish(msg)` converts the Python message to C and
the middleware serializes that, at several times the cost of handing over bytes. `MessageWriter`
writes a message type's plain CDR, little endian, from its field values, with one `struct` format
per shape (string and sequence lengths); `publish(bytes)` hands them on as they are.
"""

from __future__ import annotations

import importlib
import re
import struct
from collections.abc import Sequence
from typing import Any

import numpy as np

ENCAPSULATION_BYTES = 4  # representation identifier (2, big endian) and options (2)
_CDR_BIG_ENDIAN, _CDR_LITTLE_ENDIAN = 0x0000, 0x0001
_MAX_NANOSEC = 999_999_999
_FIELDS = {_CDR_LITTLE_ENDIAN: (struct.Struct("<iII"), struct.Struct("<d")),
           _CDR_BIG_ENDIAN: (struct.Struct(">iII"), struct.Struct(">d"))}


# A message's header.stamp (sec, nanosec) and the float64 after the header: a voltage command as
# the plants take it, from the graph's bytes or handed over in the same process.
StampedValue = tuple[int, int, float]


def stamped_value(data: bytes) -> StampedValue | None:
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


_ENCAPSULATION_LITTLE_ENDIAN = _CDR_LITTLE_ENDIAN.to_bytes(2, "big") + b"\x00\x00"
# The struct codes of the IDL primitive types rosidl names in get_fields_and_field_types().
_PRIMITIVES = {"boolean": "?", "octet": "B", "char": "B", "uint8": "B", "int8": "b", "uint16": "H", "int16": "h",
               "uint32": "I", "int32": "i", "uint64": "Q", "int64": "q", "float": "f", "double": "d"}
_SEQUENCE = re.compile(r"sequence<(\w+)>")
_STRING, _SEQUENCE_OF = "string", "sequence"


class MessageWriter:
    """The plain-CDR bytes of one message type from its field values, as rclpy's serializer gives.

    Call it with the message's fields as keywords; a nested message's value is a tuple of its own
    fields in order (a Header is `((sec, nanosec), frame_id)`), a sequence's any array-like. Fields
    may be primitives, strings, unbounded sequences of primitives and nested messages of those;
    any other field type is refused when the writer is made. A missing, extra or out-of-range value
    raises, naming the type."""

    def __init__(self, msg_type: type) -> None:
        self.type_name = msg_type.__name__
        self._fields = _fields_of(msg_type)
        self._names = tuple(name for name, _ in self._fields)
        self._name_set = frozenset(self._names)
        self._steps = _steps(self._fields)
        self._structs: dict[tuple[int, ...], struct.Struct] = {}

    def __call__(self, **values: Any) -> bytes:
        if values.keys() != self._name_set:
            missing = [name for name in self._names if name not in values]
            unknown = sorted(set(values) - set(self._names))
            raise TypeError(f"{self.type_name}: missing fields {missing}, unknown fields {unknown}")
        args: list[Any] = [_ENCAPSULATION_LITTLE_ENDIAN]
        shape: list[int] = []  # the strings' and sequences' lengths
        try:
            _flatten(self._steps, [values[name] for name in self._names], args, shape)
        except (AttributeError, TypeError, ValueError) as error:  # a string or sequence field given garbage
            raise ValueError(f"{self.type_name}: a field's value does not fit its type ({error})") from None
        key = tuple(shape)
        layout = self._structs.get(key)
        if layout is None:
            layout = self._structs[key] = struct.Struct(_format(self._fields, key))
        try:
            return layout.pack(*args)
        except struct.error as error:
            raise ValueError(f"{self.type_name}: a field's value does not fit its type ({error})") from None


# A field: (name, kind) with kind a struct code, _STRING, (_SEQUENCE_OF, code) or a nested field list.
_Field = tuple[str, Any]


def _fields_of(msg_type: type) -> list[_Field]:
    fields: list[_Field] = []
    for name, type_name in msg_type.get_fields_and_field_types().items():  # type: ignore[attr-defined]
        sequence = _SEQUENCE.fullmatch(type_name)
        if type_name in _PRIMITIVES:
            fields.append((name, _PRIMITIVES[type_name]))
        elif type_name == _STRING:
            fields.append((name, _STRING))
        elif sequence is not None and sequence[1] in _PRIMITIVES:
            fields.append((name, (_SEQUENCE_OF, _PRIMITIVES[sequence[1]])))
        elif re.fullmatch(r"\w+/\w+", type_name):
            package, nested = type_name.split("/")
            fields.append((name, _fields_of(getattr(importlib.import_module(f"{package}.msg"), nested))))
        else:
            raise TypeError(f"{msg_type.__name__}.{name}: fields of type {type_name} cannot be written")
    return fields


# How `_flatten` takes the values of a field list: a run of primitives as they are, a string or
# sequence with its length in front, a nested message field by field. Runs keep the per-field
# work in Python to one step for a whole run (MpcDiagnostics: 8 steps for its 27 fields).
_RUN, _TEXT, _ELEMENTS, _NESTED = range(4)
_Step = tuple[int, int, int, Any]  # (how, first field, field after the last, detail)


def _steps(fields: list[_Field]) -> list[_Step]:
    steps: list[_Step] = []
    for index, (_, kind) in enumerate(fields):
        if kind == _STRING:
            steps.append((_TEXT, index, index + 1, None))
        elif isinstance(kind, list):
            steps.append((_NESTED, index, index + 1, (len(kind), [name for name, _ in kind], _steps(kind))))
        elif isinstance(kind, tuple):
            steps.append((_ELEMENTS, index, index + 1, "<" + kind[1]))
        elif steps and steps[-1][0] == _RUN:
            steps[-1] = (_RUN, steps[-1][1], index + 1, None)
        else:
            steps.append((_RUN, index, index + 1, None))
    return steps


def _flatten(steps: list[_Step], values: Sequence[Any], args: list[Any], shape: list[int]) -> None:
    """The struct arguments of `values` onto `args`, each string's and sequence's length onto `shape`."""
    for how, first, end, detail in steps:
        if how == _RUN:
            args += values[first:end]
        elif how == _TEXT:
            encoded = values[first].encode()
            args += (len(encoded) + 1, encoded)  # the length counts the terminating NUL
            shape.append(len(encoded))
        elif how == _ELEMENTS:
            elements = np.ascontiguousarray(values[first], dtype=detail)
            args += (elements.size, elements.tobytes())
            shape.append(elements.size)
        else:
            count, names, nested = detail
            if len(values[first]) != count:
                raise ValueError(f"{len(values[first])} values for the {count} fields {names}")
            _flatten(nested, values[first], args, shape)


def _format(fields: list[_Field], lengths: Sequence[int]) -> str:
    """The struct format of `fields` with these string and sequence lengths (in order): each
    primitive aligned to its size from the start of the payload, as plain CDR does."""
    parts = ["<4s"]  # the encapsulation
    offset = 0
    remaining = iter(lengths)

    def put(code: str, count: int = 1, as_bytes: bool = False) -> None:
        nonlocal offset
        size = struct.calcsize(code)
        padding = -offset % size
        parts.append(f"{padding}x" * bool(padding) + (f"{count * size}s" if as_bytes else code))
        offset += padding + count * size

    def walk(fields: list[_Field]) -> None:
        nonlocal offset
        for _, kind in fields:
            if kind == _STRING:
                put("I")
                put("s", next(remaining) + 1, as_bytes=True)
            elif isinstance(kind, list):
                walk(kind)
            elif isinstance(kind, tuple):
                put("I")
                count = next(remaining)
                if count:  # an empty sequence is its count alone, without alignment
                    put(kind[1], count, as_bytes=True)
                else:
                    parts.append("0s")
            else:
                put(kind)

    walk(fields)
    return "".join(parts)

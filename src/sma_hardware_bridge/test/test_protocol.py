"""Frames: round trips, and every kind of malformed datagram or serial frame refused by name."""

import math
import struct
import zlib

import pytest
from hypothesis import given
from hypothesis import strategies as st

from sma_hardware_bridge.protocol import (
    COMMAND_BYTES,
    SAMPLE_BYTES,
    CommandFrame,
    FrameError,
    SampleFrame,
    SerialDecoder,
    encode_serial,
    sequence_after,
)

finite = st.floats(allow_nan=False, allow_infinity=False)
samples = st.builds(SampleFrame, st.integers(0, 2**32 - 1), st.integers(-(2**63), 2**63 - 1), finite, finite, finite,
                    st.none() | finite, st.none() | finite)


@given(samples)
def test_a_sample_frame_round_trips(frame):
    data = frame.encode()
    assert len(data) == SAMPLE_BYTES == 60
    assert SampleFrame.decode(data) == frame


@given(st.integers(0, 2**32 - 1), st.integers(0, 2**32 - 1), finite)
def test_a_command_frame_round_trips(sequence, answers, output):
    frame = CommandFrame(sequence, answers, output)
    assert len(frame.encode()) == COMMAND_BYTES == 24
    assert CommandFrame.decode(frame.encode()) == frame


def test_the_documented_layout():
    data = SampleFrame(7, 123, 1.0, 2.0, 3.0, None, 4.0).encode()
    assert data[:4] == b"SMAS" and data[4] == 1 and data[5] == 0x02
    assert struct.unpack_from("<Iq5d", data, 8) == (7, 123, 1.0, 2.0, 3.0, 0.0, 4.0)
    assert CommandFrame(9, 7, -1.5).encode() == struct.pack("<4sBBHIId", b"SMAC", 1, 0, 0, 9, 7, -1.5)


GOOD = SampleFrame(1, 2, 0.1, 0.2, 0.3, 0.4, 0.5).encode()


@pytest.mark.parametrize(("data", "reason"), [
    (GOOD[:-1], "length"), (GOOD + b"\0", "length"), (b"", "length"),
    (b"XXXX" + GOOD[4:], "magic"), (GOOD[:4] + b"\x02" + GOOD[5:], "version"),
    (GOOD[:5] + b"\x80" + GOOD[6:], "flags"),
    (GOOD[:20] + struct.pack("<d", math.nan) + GOOD[28:], "non_finite"),
    (GOOD[:44] + struct.pack("<d", math.inf) + GOOD[52:], "non_finite"),
    (GOOD[:52] + struct.pack("<d", -math.inf), "non_finite"),
    (CommandFrame(1, 1, 0.0).encode() + bytes(36), "magic"),
])
def test_malformed_samples_are_refused_naming_the_fault(data, reason):
    with pytest.raises(FrameError) as refused:
        SampleFrame.decode(data)
    assert refused.value.reason == reason


def test_a_channel_not_wired_may_hold_anything():
    frame = SampleFrame(1, 2, 0.1, 0.2, 0.3, None, None).encode()
    decoded = SampleFrame.decode(frame[:44] + struct.pack("<dd", math.nan, math.inf))
    assert decoded.temperature_v is None and decoded.power_v is None


def test_a_non_finite_command_is_refused():
    with pytest.raises(FrameError, match="non_finite"):
        CommandFrame.decode(struct.pack("<4sBBHIId", b"SMAC", 1, 0, 0, 1, 1, math.nan))


def test_sequences_compare_across_the_wrap():
    assert sequence_after(1, 0) and sequence_after(0, 2**32 - 1) and not sequence_after(5, 5)
    assert not sequence_after(4, 5) and not sequence_after(2**31 + 10, 5)


@given(st.lists(samples, min_size=1, max_size=5), st.integers(1, 60))
def test_serial_frames_come_out_whole_however_the_stream_is_cut(frames, chunk):
    stream = b"".join(encode_serial(f.encode()) for f in frames)
    decoder = SerialDecoder((SAMPLE_BYTES,))
    payloads = []
    for start in range(0, len(stream), chunk):
        payloads += decoder.feed(stream[start:start + chunk])
    assert [SampleFrame.decode(p) for p in payloads] == frames and decoder.errors == {}


def test_a_corrupt_serial_frame_is_dropped_and_the_next_one_still_decodes():
    good = encode_serial(GOOD)
    flipped = bytearray(good)
    flipped[10] ^= 0xFF
    wrong_length = good[:2] + bytes([99]) + good[3:]
    decoder = SerialDecoder((SAMPLE_BYTES,))
    out = decoder.feed(b"noise" + bytes(flipped) + wrong_length + good[:30])
    out += decoder.feed(good[30:])
    assert out == [GOOD]
    assert decoder.errors["checksum"] == 1 and decoder.errors["length"] >= 1 and decoder.errors["garbage"] >= 1
    assert zlib.crc32(good[2:-4]) == struct.unpack("<I", good[-4:])[0]

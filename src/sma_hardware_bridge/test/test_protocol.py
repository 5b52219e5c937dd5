"""Frames: round trips, the documented layout and MAC, and every kind of malformed, forged or
corrupt datagram or serial frame refused by name."""

import hashlib
import hmac
import math
import struct
import zlib

import pytest
from hypothesis import given
from hypothesis import strategies as st

from sma_hardware_bridge.protocol import (
    ACK_BYTES,
    COMMAND_BYTES,
    HELLO_BYTES,
    SAMPLE_BYTES,
    Ack,
    CommandFrame,
    FrameError,
    Hello,
    SampleFrame,
    SerialDecoder,
    encode_serial,
    sequence_after,
)

KEY = bytes(range(32))
SESSION = 0x1234ABCD
finite = st.floats(allow_nan=False, allow_infinity=False)
samples = st.builds(SampleFrame, st.integers(0, 2**32 - 1), st.integers(-(2**63), 2**63 - 1), finite, finite, finite,
                    st.none() | finite, st.none() | finite, st.booleans())


@given(samples, st.integers(0, 2**32 - 1))
def test_a_sample_frame_round_trips(frame, session):
    data = frame.encode(session, KEY)
    assert len(data) == SAMPLE_BYTES == 72
    assert SampleFrame.decode(data, KEY) == (session, frame)


@given(st.integers(0, 2**32 - 1), st.integers(0, 2**32 - 1), finite)
def test_a_command_frame_round_trips(sequence, answers, output):
    frame = CommandFrame(sequence, answers, output)
    assert len(frame.encode(SESSION, KEY)) == COMMAND_BYTES == 36
    assert CommandFrame.decode(frame.encode(SESSION, KEY), KEY) == (SESSION, frame)


def test_the_handshake_frames_round_trip():
    hello = Hello(bytes(16) + b"")
    assert len(hello.encode(KEY)) == HELLO_BYTES == 36 and Hello.decode(hello.encode(KEY), KEY) == hello
    ack = Ack(SESSION, b"b" * 16, b"r" * 16, 3000)
    assert len(ack.encode(KEY)) == ACK_BYTES == 56 and Ack.decode(ack.encode(KEY), KEY) == ack


def test_the_documented_layout_and_its_mac_from_the_standard_library():
    data = SampleFrame(7, 123, 1.0, 2.0, 3.0, None, 4.0, watchdog=True).encode(SESSION, KEY)
    assert data[:4] == b"SMAS" and data[4] == 2 and data[5] == 0x02 | 0x04
    assert struct.unpack_from("<IIq5d", data, 8) == (SESSION, 7, 123, 1.0, 2.0, 3.0, 0.0, 4.0)
    assert data[-8:] == hmac.new(KEY, data[:-8], hashlib.sha256).digest()[:8]
    body = struct.pack("<4sBBHIIId", b"SMAC", 2, 0, 0, SESSION, 9, 7, -1.5)
    assert CommandFrame(9, 7, -1.5).encode(SESSION, KEY) == body + hmac.new(KEY, body, hashlib.sha256).digest()[:8]


def _resealed(data, key=KEY):
    """A frame edited after sealing, with a MAC that holds again (what only a key holder can make)."""
    return data[:-8] + hmac.new(key, data[:-8], hashlib.sha256).digest()[:8]


GOOD = SampleFrame(1, 2, 0.1, 0.2, 0.3, 0.4, 0.5).encode(SESSION, KEY)


@pytest.mark.parametrize(("data", "reason"), [
    (GOOD[:-1], "length"), (GOOD + b"\0", "length"), (b"", "length"),
    (b"XXXX" + GOOD[4:], "magic"), (GOOD[:4] + b"\x01" + GOOD[5:], "version"),
    (GOOD[:30] + bytes([GOOD[30] ^ 1]) + GOOD[31:], "mac"), (GOOD[:-1] + bytes([GOOD[-1] ^ 1]), "mac"),
    (SampleFrame(1, 2, 0.1, 0.2, 0.3, 0.4, 0.5).encode(SESSION, b"another key, 32 bytes long......"), "mac"),
    (_resealed(GOOD[:5] + b"\x80" + GOOD[6:]), "flags"),
    (_resealed(GOOD[:24] + struct.pack("<d", math.nan) + GOOD[32:]), "non_finite"),
    (_resealed(GOOD[:48] + struct.pack("<d", math.inf) + GOOD[56:]), "non_finite"),
    (_resealed(GOOD[:56] + struct.pack("<d", -math.inf) + GOOD[64:]), "non_finite"),
    (CommandFrame(1, 1, 0.0).encode(SESSION, KEY) + bytes(36), "magic"),
])
def test_malformed_samples_are_refused_naming_the_fault(data, reason):
    with pytest.raises(FrameError) as refused:
        SampleFrame.decode(data, KEY)
    assert refused.value.reason == reason


def test_a_channel_not_wired_may_hold_anything():
    frame = SampleFrame(1, 2, 0.1, 0.2, 0.3, None, None).encode(SESSION, KEY)
    _session, decoded = SampleFrame.decode(_resealed(frame[:48] + struct.pack("<dd", math.nan, math.inf) + frame[64:]),
                                           KEY)
    assert decoded.temperature_v is None and decoded.power_v is None


def test_a_non_finite_command_is_refused():
    with pytest.raises(FrameError, match="non_finite"):
        CommandFrame.decode(_resealed(struct.pack("<4sBBHIIId8s", b"SMAC", 2, 0, 0, 1, 1, 1, math.nan, bytes(8))), KEY)


def test_sequences_compare_across_the_wrap():
    assert sequence_after(1, 0) and sequence_after(0, 2**32 - 1) and not sequence_after(5, 5)
    assert not sequence_after(4, 5) and not sequence_after(2**31 + 10, 5)


@given(st.lists(samples, min_size=1, max_size=5), st.integers(1, 60))
def test_serial_frames_come_out_whole_however_the_stream_is_cut(frames, chunk):
    stream = b"".join(encode_serial(f.encode(SESSION, KEY)) for f in frames)
    decoder = SerialDecoder((SAMPLE_BYTES,))
    payloads = []
    for start in range(0, len(stream), chunk):
        payloads += decoder.feed(stream[start:start + chunk])
    assert [SampleFrame.decode(p, KEY)[1] for p in payloads] == frames and decoder.errors == {}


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

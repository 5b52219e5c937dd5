"""The CDR reader against the middleware's own serializer (rclpy) and rosbags' big-endian one."""

import math

from hypothesis import given, settings
from hypothesis import strategies as st
from rclpy.serialization import serialize_message
from rosbags.typesys import Stores, get_typestore
from sensor_msgs.msg import Temperature

from sma_common.cdr import stamped_value
from sma_interfaces.msg import TipDeflection, WirePower

stamps = st.tuples(st.integers(-(2**31), 2**31 - 1), st.integers(0, 999_999_999))
frame_ids = st.text(st.characters(codec="ascii", exclude_characters="\x00"), max_size=19)
values = st.floats(allow_nan=True, allow_infinity=True)


def _same(a: float, b: float) -> bool:
    return a == b or (math.isnan(a) and math.isnan(b))


@settings(max_examples=300)
@given(stamp=stamps, frame_id=frame_ids, value=values, kind=st.sampled_from([TipDeflection, WirePower, Temperature]))
def test_the_stamp_and_value_of_every_sensor_message_as_rclpy_serializes_it(stamp, frame_id, value, kind):
    field = {TipDeflection: "deflection", WirePower: "power", Temperature: "temperature"}[kind]
    msg = kind(**{field: value})
    msg.header.stamp.sec, msg.header.stamp.nanosec = stamp
    msg.header.frame_id = frame_id
    read = stamped_value(serialize_message(msg))
    assert read is not None and read[:2] == stamp and _same(read[2], value)


@given(stamp=stamps, frame_id=frame_ids, value=values)
def test_big_endian_cdr_as_rosbags_serializes_it(stamp, frame_id, value):
    store = get_typestore(Stores.ROS2_JAZZY)
    types = store.types
    msg = types["sensor_msgs/msg/Temperature"](
        header=types["std_msgs/msg/Header"](stamp=types["builtin_interfaces/msg/Time"](*stamp), frame_id=frame_id),
        temperature=value, variance=0.0)
    read = stamped_value(store.serialize_cdr(msg, "sensor_msgs/msg/Temperature", little_endian=False).tobytes())
    assert read is not None and read[:2] == stamp and _same(read[2], value)


def test_malformed_bytes_are_refused():
    msg = TipDeflection(deflection=1.0)
    msg.header.frame_id = "tip"
    good = serialize_message(msg)
    assert stamped_value(good) is not None
    for length in range(len(good)):  # every truncation (the deflection is the last field)
        assert stamped_value(good[:length]) is None, length
    bad_nanosec = good[:8] + (10**9).to_bytes(4, "little") + good[12:]
    huge_string = good[:12] + (2**32 - 1).to_bytes(4, "little") + good[16:]
    xcdr2 = b"\x00\x07" + good[2:]
    for data in (b"", b"garbage", bad_nanosec, huge_string, xcdr2, b"\x00\x01\x00\x00" + b"\xff" * 40):
        assert stamped_value(data) is None, data

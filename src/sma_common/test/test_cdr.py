"""The CDR reader against the middleware's own serializer (rclpy) and rosbags' big-endian one;
the CDR writer against rclpy's deserializer."""

import math

import numpy as np
import pytest
from builtin_interfaces.msg import Time
from hypothesis import given, settings
from hypothesis import strategies as st
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.typesys import Stores, get_typestore
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu, Temperature

from sma_common.cdr import MessageWriter, stamped_value
from sma_interfaces.msg import MpcDiagnostics, TipDeflection, VoltageCommand, WirePower

stamps = st.tuples(st.integers(-(2**31), 2**31 - 1), st.integers(0, 999_999_999))
frame_ids = st.text(st.characters(codec="ascii", exclude_characters="\x00"), max_size=19)
values = st.floats(allow_nan=True, allow_infinity=True)


def _same(a: float, b: float) -> bool:
    return a == b or (math.isnan(a) and math.isnan(b))


@settings(max_examples=300, deadline=None)
@given(stamp=stamps, frame_id=frame_ids, value=values, kind=st.sampled_from([TipDeflection, WirePower, Temperature]))
def test_the_stamp_and_value_of_every_sensor_message_as_rclpy_serializes_it(stamp, frame_id, value, kind):
    field = {TipDeflection: "deflection", WirePower: "power", Temperature: "temperature"}[kind]
    msg = kind(**{field: value})
    msg.header.stamp.sec, msg.header.stamp.nanosec = stamp
    msg.header.frame_id = frame_id
    read = stamped_value(serialize_message(msg))
    assert read is not None and read[:2] == stamp and _same(read[2], value)


@settings(deadline=None)  # wall-clock deadlines flake on a loaded machine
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


# -- writing -------------------------------------------------------------------------------------
texts = st.text(st.characters(codec="utf-8", exclude_characters="\x00", exclude_categories=("Cs",)), max_size=12)
uint32s = st.integers(0, 2**32 - 1)
float_lists = st.lists(st.floats(allow_nan=False), max_size=12)


def _written_and_read(kind, **fields):
    """`fields` written by MessageWriter, read back by rclpy's own deserializer."""
    return deserialize_message(MessageWriter(kind)(**fields), kind)


@settings(deadline=None)  # wall-clock deadlines flake on a loaded machine
@given(stamp=stamps, frame_id=texts, values=st.tuples(values, values, values))
def test_every_stamped_sample_reads_back_as_written(stamp, frame_id, values):
    deflection, power, temperature = values
    read = _written_and_read(TipDeflection, header=(stamp, frame_id), deflection=deflection)
    assert (read.header.stamp.sec, read.header.stamp.nanosec, read.header.frame_id) == (*stamp, frame_id)
    assert _same(read.deflection, deflection)
    read = _written_and_read(WirePower, header=(stamp, frame_id), power=power, voltage=temperature, current=deflection)
    assert [_same(a, b) for a, b in ((read.power, power), (read.voltage, temperature), (read.current, deflection))]
    read = _written_and_read(Temperature, header=(stamp, frame_id), temperature=temperature, variance=0.0)
    assert _same(read.temperature, temperature) and read.variance == 0.0
    assert _written_and_read(VoltageCommand, header=(stamp, ""), voltage=0.0).header.stamp.nanosec == stamp[1]
    assert _written_and_read(Clock, clock=stamp).clock == Time(sec=stamp[0], nanosec=stamp[1])


@settings(max_examples=300, deadline=None)
@given(stamp=stamps, names=st.tuples(texts, texts), predictions=st.tuples(float_lists, float_lists, float_lists),
       small=st.integers(0, 255), counts=st.lists(uint32s, min_size=10, max_size=10),
       reals=st.lists(st.floats(allow_nan=False), min_size=7, max_size=7), flag=st.booleans())
def test_the_diagnostics_read_back_as_written_whatever_their_strings_and_sequences(stamp, names, predictions, small,
                                                                                   counts, reals, flag):
    """Every field of the one message with strings and sequences between its numbers, whose
    alignment then shifts: against the message rclpy builds from the same values."""
    scalars = dict(zip(["status", "safety_action"], [small, 255 - small], strict=True))
    scalars |= dict(zip(["iterations", "deadline_misses", "rejected_non_finite", "rejected_bad_stamp",
                         "rejected_implausible", "stale_data_ticks", "over_temperature_ticks", "solver_failures",
                         "invalid_solutions", "rejected_malformed"], counts, strict=True))
    scalars |= dict(zip(["solve_time", "tick_time", "objective", "slack_temperature", "slack_power",
                         "planned_voltage", "voltage"], reals, strict=True))
    scalars |= dict(status_name=names[0], solver_name=names[1], fallback_active=flag, floor_yielded=not flag,
                    watchdog_trips=counts[0] // 3, several_sources_ticks=counts[1] // 5)
    sequences = dict(zip(["predicted_deflection", "predicted_temperature", "predicted_power"], predictions,
                         strict=True))
    sequences |= dict(zip(["wire_heating_factor", "wire_cooling_factor", "limit_margin"], predictions, strict=True))
    sequences |= dict(wire_heating_factor_std=predictions[0][:2], wire_cooling_factor_std=[])
    scalars |= dict(ambient_offset=reals[0], ambient_offset_std=reals[-1])
    expected = MpcDiagnostics(**scalars, **sequences)
    expected.header.stamp = Time(sec=stamp[0], nanosec=stamp[1])
    read = _written_and_read(MpcDiagnostics, header=(stamp, ""), **scalars,
                             **{name: np.array(values) for name, values in sequences.items()})
    assert read == expected
    # Bytes as rclpy's, but for what the padding holds: a subscriber of another middleware reads the same.
    written = MessageWriter(MpcDiagnostics)(header=(stamp, ""), **scalars, **sequences)
    assert deserialize_message(serialize_message(read), MpcDiagnostics) == deserialize_message(written, MpcDiagnostics)


def test_a_missing_or_unknown_field_is_refused_by_name():
    write = MessageWriter(TipDeflection)
    with pytest.raises(TypeError, match=r"TipDeflection: missing fields \['deflection'\]"):
        write(header=((0, 0), ""))
    with pytest.raises(TypeError, match=r"missing fields \['deflection'\], unknown fields \['deflektion'\]"):
        write(header=((0, 0), ""), deflektion=1.0)
    with pytest.raises(TypeError, match=r"missing fields \[\], unknown fields \['deflektion'\]"):
        write(header=((0, 0), ""), deflektion=1.0, deflection=1.0)


def test_a_value_that_does_not_fit_its_field_is_refused():
    write = MessageWriter(TipDeflection)
    with pytest.raises(ValueError, match="TipDeflection: a field's value does not fit"):
        write(header=((0, 2**32), ""), deflection=1.0)  # nanosec is uint32
    with pytest.raises(ValueError, match="TipDeflection: a field's value does not fit"):
        write(header=((0, 0), ""), deflection="1.0")
    with pytest.raises(ValueError, match=r"1 values for the 2 fields \['stamp', 'frame_id'\]"):
        write(header=((0, 0),), deflection=1.0)
    with pytest.raises(ValueError, match="TipDeflection: a field's value does not fit"):
        write(header=((0, 0), 7), deflection=1.0)  # frame_id is a string
    with pytest.raises(ValueError, match="MpcDiagnostics: a field's value does not fit"):
        MessageWriter(MpcDiagnostics)(**_diagnostics_fields(predicted_power=["not a number"]))


def _diagnostics_fields(**changed):
    fields = {name: 0 for name, kind in MpcDiagnostics.get_fields_and_field_types().items() if "int" in kind}
    fields |= {name: 0.0 for name, kind in MpcDiagnostics.get_fields_and_field_types().items() if kind == "double"}
    fields |= dict(header=((0, 0), ""), status_name="SOLVED", solver_name="daqp", fallback_active=False,
                   floor_yielded=False, predicted_deflection=[], predicted_temperature=[], predicted_power=[],
                   wire_heating_factor=[], wire_heating_factor_std=[], wire_cooling_factor=[],
                   wire_cooling_factor_std=[], limit_margin=[])
    return fields | changed


def test_a_type_with_fields_it_cannot_write_is_refused_when_the_writer_is_made():
    with pytest.raises(TypeError, match=r"Imu.orientation_covariance: fields of type double\[9\] cannot be written"):
        MessageWriter(Imu)

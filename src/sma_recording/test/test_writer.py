"""The bag writer against independent readers: rosbags and the mcap library read what it writes,
with each compression; what it has flushed is on disk before it closes (the crash-loss bound)."""

import io
import time

import pytest
import yaml
from mcap.exceptions import EndOfFile
from mcap.reader import make_reader
from mcap.records import Chunk, Message
from mcap.stream_reader import StreamReader
from rosbags.rosbag2 import Reader

from sma_common import topics
from sma_recording.bag_format import typestore
from sma_recording.writer import FLUSH_PERIOD_S, BagWriter, Compression

TYPE = "sma_interfaces/msg/TipDeflection"


def deflection(value: float) -> bytes:
    types = typestore().types
    header = types["std_msgs/msg/Header"](types["builtin_interfaces/msg/Time"](0, 0), "laser_sensor")
    return bytes(typestore().serialize_cdr(types[TYPE](header, value), TYPE))


@pytest.mark.parametrize("compression", list(Compression))
def test_rosbags_and_mcap_read_back_every_message_with_its_qos_and_type_hash(tmp_path, compression):
    bag = tmp_path / "closed_loop"
    writer = BagWriter(bag, {"sma.run": "closed_loop"}, compression)
    topic = writer.add_topic("/tip_deflection", TYPE, topics.STREAM_QOS)
    for tick in range(500):
        writer.write(topic, tick * 1_000_000, deflection(tick * 1e-6), tick + 1)
    writer.close({"sma.recorder": "{}"})

    with Reader(bag) as reader:
        values = [typestore().deserialize_cdr(raw, TYPE).deflection for _, _, raw in reader.messages()]
        assert reader.message_count == 500
    metadata = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert metadata["custom_data"] == {"sma.run": "closed_loop", "sma.recorder": "{}"}
    assert values == pytest.approx([tick * 1e-6 for tick in range(500)])
    with (bag / "closed_loop.mcap").open("rb") as stream:
        mcap = make_reader(stream, validate_crcs=True)
        (channel,) = mcap.get_summary().channels.values()
        sequences = [message.sequence for _, _, message in mcap.iter_messages()]
        assert sequences == list(range(1, 501))
    assert channel.metadata["topic_type_hash"].startswith("RIHS01_")
    assert yaml.safe_load(channel.metadata["offered_qos_profiles"])[0]["durability"] == "volatile"
    chunks = {record.compression for record in StreamReader(str(bag / "closed_loop.mcap"), emit_chunks=True).records
              if isinstance(record, Chunk)}
    assert chunks == {"" if compression is Compression.NONE else compression.value}


def test_what_is_flushed_is_on_disk_before_the_bag_is_closed(tmp_path):
    """A recorder killed now would leave these messages readable: nothing waits in memory longer
    than FLUSH_PERIOD_S."""
    bag = tmp_path / "closed_loop"
    writer = BagWriter(bag, {"sma.run": "closed_loop"})
    topic = writer.add_topic("/tip_deflection", TYPE, topics.STREAM_QOS)
    for tick in range(100):
        writer.write(topic, tick * 1_000_000, deflection(0.0), tick + 1)
    time.sleep(FLUSH_PERIOD_S)  # the flush is due after this much wall time
    writer.flush_if_due()
    on_disk = (bag / "closed_loop.mcap").read_bytes()
    messages = []
    with pytest.raises(EndOfFile):  # no summary yet: the file ends after the flushed chunks
        for record in StreamReader(io.BytesIO(on_disk), validate_crcs=True).records:
            messages += [record] if isinstance(record, Message) else []
    assert len(messages) == 100
    writer.close({})


def test_a_chunk_never_spans_more_than_the_flush_period_of_bag_time_however_fast_it_is_written():
    """Lockstep runs faster than the clock: 2 s of messages written at once still close a chunk
    every FLUSH_PERIOD_S of bag time, so a kill loses no more of the run than that."""
    import tempfile
    from pathlib import Path

    with tempfile.TemporaryDirectory() as folder:
        bag = Path(folder) / "closed_loop"
        writer = BagWriter(bag, {"sma.run": "closed_loop"})
        topic = writer.add_topic("/tip_deflection", TYPE, topics.STREAM_QOS)
        for tick in range(2000):  # 1 ms apart, written in no time
            writer.write(topic, tick * 1_000_000, deflection(0.0), tick + 1)
        writer.close({})
        chunks = [record for record in StreamReader(str(bag / "closed_loop.mcap"), emit_chunks=True).records
                  if isinstance(record, Chunk)]
    spans_ns = [chunk.message_end_time - chunk.message_start_time for chunk in chunks]
    assert len(chunks) >= 2.0 / FLUSH_PERIOD_S and max(spans_ns) < FLUSH_PERIOD_S * 1e9

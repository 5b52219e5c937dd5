"""What `sma recover` calls damage, and the bag it rebuilds: an empty or half-written
metadata.yaml is damage (every reader refuses it), a phase without an MCAP file is an error, and
metadata.yaml is never left half-written by its writer."""

from pathlib import Path

import pytest
from rosbags.rosbag2 import Reader

from sma_common import topics
from sma_recording.errors import BagError
from sma_recording.recover import bags_of, needs_recovery, recover
from sma_recording.writer import BagWriter

TYPE = "sma_interfaces/msg/TipDeflection"
MESSAGES = 300


def finished_bag(directory: Path) -> Path:
    from test_writer import deflection  # the same messages as the writer's tests

    bag = directory / "closed_loop"
    writer = BagWriter(bag, {"sma.run": "closed_loop"})
    topic = writer.add_topic("/tip_deflection", TYPE, topics.STREAM_QOS)
    for tick in range(MESSAGES):
        writer.write(topic, tick * 1_000_000, deflection(tick * 1e-6), tick + 1)
    writer.close({"sma.recorder": "{}"})
    return bag


@pytest.mark.parametrize("damage", ["empty", "half", "not yaml", "names another file"])
def test_a_damaged_metadata_yaml_needs_recovery_and_recovery_gives_every_message_back(tmp_path, damage):
    bag = finished_bag(tmp_path)
    assert not needs_recovery(bag)
    metadata = bag / "metadata.yaml"
    text = metadata.read_text()
    metadata.write_text({"empty": "", "half": text[: len(text) // 2], "not yaml": "\x00: [",
                         "names another file": text.replace("closed_loop.mcap", "other.mcap")}[damage])
    assert needs_recovery(bag)
    assert recover(bag).messages == MESSAGES
    assert not needs_recovery(bag)
    with Reader(bag) as reader:
        assert reader.message_count == MESSAGES


def test_a_phase_without_an_mcap_file_is_an_error_not_skipped(tmp_path):
    bag = finished_bag(tmp_path)
    (bag / "closed_loop.mcap").rename(bag / "closed_loop.mcap.partial")
    with pytest.raises(BagError, match=r"closed_loop: no MCAP file to recover \(it holds closed_loop.mcap.partial"):
        bags_of(tmp_path)


def test_a_rebuild_that_fails_leaves_the_bag_as_it_was_and_no_staging_behind(tmp_path, monkeypatch):
    import errno

    bag = finished_bag(tmp_path)
    (bag / "metadata.yaml").write_text("")
    before = (bag / "closed_loop.mcap").read_bytes()

    def disk_full(self, _custom_data):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(BagWriter, "close", disk_full)
    with pytest.raises(OSError, match="No space left"):
        recover(bag)
    assert (bag / "closed_loop.mcap").read_bytes() == before
    assert [path.name for path in tmp_path.iterdir()] == ["closed_loop"]  # no .closed_loop.recovering

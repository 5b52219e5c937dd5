"""The recorder: the run's topics into a rosbag2 directory with MCAP storage (metadata.yaml +
.mcap), readable by `ros2 bag info/play`, rosbags and the mcap tools (`bag_writer.py`: CRCs,
compressed chunks, at most FLUSH_PERIOD_S lost to a SIGKILL, `sma recover` for what is left).

Messages are taken serialised, straight from the middleware (rclpy's wait set, as
`rclpy.wait_for_message` does: the EventsExecutor cannot hand over a message's info), and
written as they are; the bag time of a message is its own stamp (header.stamp, or /clock's
clock), so a lockstep run's bag is on its simulated timeline. What it receives is counted
against the publishers' sequence numbers (one publisher per topic, numbered from 1): the
difference is reported as dropped. On SIGINT or SIGTERM it goes on taking messages until its
publishers have gone (at most STOP_GRACE_S: nodes stopped at the same moment still send their
last messages), then writes the counts into the bag's metadata and closes the bag.
"""

from __future__ import annotations

import json
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

import rclpy
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.subscription import Subscription

from sma_beam_model.catalog import model_path, scenario_path
from sma_beam_model.scenario import load_scenario_file
from sma_common import topics
from sma_common.message_types import message_class
from sma_common.process import ros_process
from sma_common.sensors import SENSOR_TOPICS
from sma_recording.bag_format import MODEL_KEY, PHASES, RECORDER_KEY, RUN_KEY, SCENARIO_KEY, TOPIC_TYPES, stamp_ns
from sma_recording.writer import FLUSH_PERIOD_S, BagWriter, Compression

WAIT_NS = int(FLUSH_PERIOD_S * 1e9)  # wake at least this often: to see a stop request, and to flush
STOP_GRACE_S = 5.0  # longer than the MPC waits for its final 0 V to be acknowledged (3 s)


@dataclass
class TopicCount:
    received: int = 0
    last_sequence: int = 0

    @property
    def dropped(self) -> int:
        return max(self.last_sequence - self.received, 0)


@dataclass
class Counts:
    topics: dict[str, TopicCount] = field(default_factory=dict)

    def add(self, topic: str, sequence: int | None) -> None:
        count = self.topics.setdefault(topic, TopicCount())
        count.received += 1
        if sequence is not None:
            count.last_sequence = max(count.last_sequence, sequence)

    def as_dict(self) -> dict[str, dict[str, int]]:
        return {topic: {"received": c.received, "dropped": c.dropped} for topic, c in sorted(self.topics.items())}


def run_data(scenario: str, run: str) -> dict[str, str]:
    """What a bag carries about its run, so that it needs nothing beside it."""
    scenario_file = scenario_path(scenario)
    model = load_scenario_file(scenario_file).model
    return {RUN_KEY: run, SCENARIO_KEY: scenario_file.read_text(),
            MODEL_KEY: model_path(model, scenario_file.parent).read_text()}


@dataclass(frozen=True)
class Recording:
    """What to record where. `ready_file` is created once every topic has a matched publisher, so
    that a run can start without losing its first messages. With `plant_topics_last` the plant's
    topics are subscribed only once every other topic has a publisher: a simulator that waits for
    its subscribers (a launch's autostart) then starts only when the recorder hears the controller too."""

    output: Path
    topics: list[str]
    scenario: str
    run: str
    ready_file: Path | None = None
    compression: Compression = Compression.ZSTD
    plant_topics_last: bool = False


def record(recording: Recording, stop: threading.Event) -> Counts:
    """Record until `stop` is set; returns what was received."""
    topic_names, ready_file = recording.topics, recording.ready_file
    writer = BagWriter(recording.output, run_data(recording.scenario, recording.run), recording.compression)
    node = rclpy.create_node("recorder")
    subscriptions: list[Subscription] = []
    connections: list[str] = []
    counts = Counts()

    def subscribe(names: list[str]) -> None:
        for name in names:
            sub = node.create_subscription(message_class(TOPIC_TYPES[name]), name, lambda _: None,
                                           topics.recorder_qos(name), raw=True)
            # Each topic's offered QoS as the contract has our publishers offer it (topics.py).
            connections.append(writer.add_topic(sub.topic_name, TOPIC_TYPES[name], topics.publisher_qos(name)))
            subscriptions.append(sub)
            counts.topics[sub.topic_name] = TopicCount()

    later = [name for name in topic_names if name in SENSOR_TOPICS] if recording.plant_topics_last else []
    subscribe([name for name in topic_names if name not in later])
    wait_set = _rclpy.WaitSet(len(topic_names), 0, 0, 0, 0, 0, node.context.handle)
    waiting_for_publishers = ready_file is not None

    def wait_and_take() -> None:
        wait_set.clear_entities()
        for sub in subscriptions:
            wait_set.add_subscription(sub.handle)
        wait_set.wait(WAIT_NS)
        _take_all(subscriptions, connections, writer, counts)
        writer.flush_if_due()

    try:
        while not stop.is_set():
            if later and all(sub.get_publisher_count() > 0 for sub in subscriptions):
                subscribe(later)
                later = []
            if waiting_for_publishers and not later and all(sub.get_publisher_count() > 0 for sub in subscriptions):
                assert ready_file is not None
                ready_file.touch()
                waiting_for_publishers = False
            wait_and_take()
        # Stopped together with the nodes (SIGTERM to a process group, a launch's shutdown): their
        # last messages, the MPC's 0 V among them, are still on the way; take them until the
        # publishers have gone, for at most STOP_GRACE_S.
        deadline = time.monotonic() + STOP_GRACE_S
        while any(sub.get_publisher_count() > 0 for sub in subscriptions) and time.monotonic() < deadline:
            wait_and_take()
        _take_all(subscriptions, connections, writer, counts)  # what is still queued
    finally:
        try:
            writer.close({RECORDER_KEY: json.dumps(counts.as_dict())})
        finally:
            node.destroy_node()
    return counts


def _take_all(subscriptions: list[Subscription], connections: list[str], writer: BagWriter, counts: Counts) -> None:
    for sub, topic in zip(subscriptions, connections, strict=True):
        while True:
            taken = sub.handle.take_message(sub.msg_type, True)
            if taken is None:
                break
            data, info = taken
            sequence = info.get("publication_sequence_number")
            writer.write(topic, stamp_ns(data), data, sequence or 0)
            counts.add(topic, sequence)


def main(argv: list[str] | None = None) -> int:
    """recorder OUTPUT_DIR --scenario S --run closed_loop|open_loop [--topic T ...] [--ros-args ...]"""
    import argparse

    args = rclpy.utilities.remove_ros_args(sys.argv if argv is None else ["recorder", *argv])[1:]
    parser = argparse.ArgumentParser(prog="recorder", description=__doc__.split("\n\n")[0])
    parser.add_argument("output", type=Path, help="bag directory to create (must not exist)")
    parser.add_argument("--scenario", required=True, help="the run's scenario (stored in the bag)")
    parser.add_argument("--run", required=True, choices=PHASES)
    parser.add_argument("--topic", dest="topics", action="append", choices=sorted(TOPIC_TYPES),
                        help="topic to record (repeatable; default: all)")
    parser.add_argument("--ready-file", type=Path, help="created once every topic has a publisher")
    parser.add_argument("--plant-topics-last", action="store_true",
                        help="subscribe to the plant's measurement topics only once every other topic has a "
                             "publisher (a simulator waiting for its subscribers then waits for this too)")
    parser.add_argument("--compression", choices=[c.value for c in Compression], default=Compression.ZSTD.value,
                        help="compression of the MCAP chunks (default: %(default)s)")
    options = parser.parse_args(args)
    with ros_process(sys.argv if argv is None else ["recorder", *argv], exiting=True) as stop:
        counts = record(Recording(options.output, options.topics or sorted(TOPIC_TYPES), options.scenario,
                                  options.run, options.ready_file, Compression(options.compression),
                                  options.plant_topics_last), stop)
    received = sum(c.received for c in counts.topics.values())
    dropped = sum(c.dropped for c in counts.topics.values())
    print(f"recorder: {received} messages in {options.output}, {dropped} dropped", flush=True)
    return 0

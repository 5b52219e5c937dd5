"""`sma play BAG`: republish a bag's messages with their original timing (scaled by --rate), and
optionally /clock with the bag's time, so that nodes on sim time follow the recording."""

from __future__ import annotations

import time
from pathlib import Path

from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.publisher import Publisher
from rosbags.rosbag2 import Reader
from rosgraph_msgs.msg import Clock

from sma_beam_model.errors import ConfigError
from sma_common import topics
from sma_common.message_types import message_class
from sma_common.stamps import from_nanoseconds
from sma_recording.errors import PlaybackError
from sma_recording.reader import bag_errors, check_integrity

WAIT_TIMEOUT_S = 60.0


def _wait_for_subscribers(publishers: list[Publisher], count: int) -> None:
    deadline = time.monotonic() + WAIT_TIMEOUT_S
    while any(p.get_subscription_count() < count for p in publishers):
        if time.monotonic() > deadline:
            raise PlaybackError(f"fewer than {count} subscriber(s) after {WAIT_TIMEOUT_S:.0f} s")
        time.sleep(0.05)  # discovery runs in the middleware's own threads


def play(node: Node, bag_path: Path, rate: float = 1.0, clock: bool = False,
         only: list[str] | None = None, wait_for: int = 0) -> int:
    """Publish the bag's messages in order at their bag times / rate; returns how many were sent.
    With `wait_for`, start once every topic has that many subscribers (at most WAIT_TIMEOUT_S)."""
    if not rate > 0:
        raise ConfigError("--rate", f"must be positive, got {rate}")
    sent = 0
    check_integrity(bag_path)
    with bag_errors(bag_path), Reader(bag_path) as reader:
        names = None if only is None else {name.strip("/") for name in only}  # with or without the slash
        wanted = [c for c in reader.connections if c.topic != topics.CLOCK
                  and (names is None or c.topic.strip("/") in names)]
        if not wanted:
            recorded = ", ".join(sorted(c.topic for c in reader.connections))
            raise ConfigError("--topic", f"no recorded topic matches {sorted(only or [])} (the bag has {recorded})")
        publishers = {c.id: node.create_publisher(message_class(c.msgtype), c.topic, topics.publisher_qos(c.topic))
                      for c in wanted}
        clock_publisher = node.create_publisher(Clock, topics.CLOCK, topics.STREAM_QOS) if clock else None
        _wait_for_subscribers([*publishers.values(), *([clock_publisher] if clock_publisher else [])], wait_for)
        wall_start, bag_start, clock_ns = time.monotonic(), None, None
        for connection, timestamp, raw in reader.messages(connections=wanted):
            bag_start = timestamp if bag_start is None else bag_start
            delay = wall_start + (timestamp - bag_start) * 1e-9 / rate - time.monotonic()
            if delay > 0:
                time.sleep(delay)  # pacing the replay, not waiting on an event
            if clock_publisher is not None and timestamp != clock_ns:  # once per time step, not per message
                clock_publisher.publish(Clock(clock=from_nanoseconds(timestamp)))
                clock_ns = timestamp
            publishers[connection.id].publish(raw)
            sent += 1
    # Reliable delivery of the last samples needs this process alive until they are acknowledged.
    for publisher in publishers.values():
        publisher.wait_for_all_acked(Duration(seconds=WAIT_TIMEOUT_S))
    return sent


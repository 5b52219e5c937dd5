"""Each node's own count of the messages it published, per topic, written as the node stops (after
its last messages were acknowledged): a run proves that its bags are complete from these, which do
not depend on what was recorded (a recorder that lagged, stalled or lost a tail cannot hide it)."""

from __future__ import annotations

import json
from collections import Counter
from collections.abc import Callable
from pathlib import Path
from typing import Any

from .atomic_file import write_atomically

PARAMETER = "published_counts_file"
DESCRIPTION = ("Where to write, as the node stops, how many messages it published on each topic (JSON): the "
               "run's proof that its bags are complete; empty: nowhere")


class CountedPublisher:
    """An rclpy publisher (a lifecycle one too) that counts what it publishes, not counting what an
    inactive lifecycle publisher drops; anything else goes to `publisher`, which is also what
    the node's destroy_publisher takes."""

    __slots__ = ("_managed", "count", "publisher")

    def __init__(self, publisher: Any) -> None:
        self.publisher, self.count = publisher, 0
        self._managed = hasattr(publisher, "is_activated")

    def publish(self, message: Any) -> None:
        self.publisher.publish(message)
        if not self._managed or self.publisher.is_activated:
            self.count += 1

    def __getattr__(self, name: str) -> Any:
        return getattr(self.publisher, name)


class PublishedCounts:
    """One node's counting publishers; the counts outlive a publisher destroyed and made again (a
    lifecycle cleanup and configure)."""

    def __init__(self) -> None:
        self._publishers: list[CountedPublisher] = []

    def counting(self, create_publisher: Callable[..., Any]) -> Callable[..., CountedPublisher]:
        """`create_publisher` (the node's, or its create_lifecycle_publisher) making counted ones."""
        def create(*args: Any, **kwargs: Any) -> CountedPublisher:
            self._publishers.append(CountedPublisher(create_publisher(*args, **kwargs)))
            return self._publishers[-1]
        return create

    def counts(self) -> dict[str, int]:
        """Resolved topic name -> messages published on it."""
        totals: Counter[str] = Counter()
        for counted in self._publishers:
            totals[counted.publisher.topic_name] += counted.count
        return dict(totals)

    def write(self, path: str) -> None:
        """The counts into `path` (nothing where it is empty), whole or not at all."""
        if path:
            write_atomically(Path(path), json.dumps(self.counts(), indent=2, sort_keys=True))


def read_published_counts(directory: Path) -> dict[str, int]:
    """Topic -> the messages every node that wrote its counts into `directory` published on it."""
    totals: Counter[str] = Counter()
    for path in sorted(directory.glob("*.json")):
        totals.update(json.loads(path.read_text()))
    return dict(totals)

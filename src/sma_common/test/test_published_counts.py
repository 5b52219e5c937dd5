"""A node's own count of what it published: every publish counted once, none that an inactive
lifecycle publisher drops, kept across a publisher made again, written whole and summed per topic."""

import json

from sma_common.published_counts import PublishedCounts, read_published_counts


class FakePublisher:
    def __init__(self, topic, managed=False):
        self.topic_name, self.sent = topic, []
        if managed:
            self.is_activated = False

    def publish(self, message):
        if getattr(self, "is_activated", True):
            self.sent.append(message)

    def get_subscription_count(self):
        return 3


def test_every_message_sent_is_counted_and_the_rest_goes_to_the_publisher():
    published = PublishedCounts()
    create = published.counting(FakePublisher)
    samples, status = create("/tip_deflection"), create("/shield_status")
    for value in range(5):
        samples.publish(value)
    status.publish("final")
    assert published.counts() == {"/tip_deflection": 5, "/shield_status": 1}
    assert samples.publisher.sent == list(range(5)) and samples.get_subscription_count() == 3


def test_an_inactive_lifecycle_publisher_drops_and_so_counts_nothing():
    published = PublishedCounts()
    commands = published.counting(lambda topic: FakePublisher(topic, managed=True))("/voltage_command")
    commands.publish(0.0)  # inactive: dropped by rclpy
    commands.publisher.is_activated = True
    commands.publish(1.0)
    assert commands.publisher.sent == [1.0] and published.counts() == {"/voltage_command": 1}


def test_counts_outlive_a_publisher_made_again():
    published = PublishedCounts()
    create = published.counting(FakePublisher)
    first = create("/voltage_command")
    first.publish(1)
    second = create("/voltage_command")  # cleanup, configure
    second.publish(2)
    second.publish(3)
    assert published.counts() == {"/voltage_command": 3}


def test_written_counts_of_several_nodes_are_summed_per_topic(tmp_path):
    for node, count in (("bridge", 4), ("other", 2)):
        published = PublishedCounts()
        publisher = published.counting(FakePublisher)("/shield_status")
        for _ in range(count):
            publisher.publish(None)
        published.write(str(tmp_path / f"{node}.json"))
    assert json.loads((tmp_path / "bridge.json").read_text()) == {"/shield_status": 4}
    assert read_published_counts(tmp_path) == {"/shield_status": 6}
    PublishedCounts().write("")  # empty: nowhere
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bridge.json", "other.json"]

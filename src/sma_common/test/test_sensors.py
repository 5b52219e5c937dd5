"""The sensors' publishers: which message of a sample goes out first, and what each carries."""

from dataclasses import dataclass

import pytest
from rclpy.serialization import deserialize_message

from sma_common.message_types import message_class
from sma_common.sensors import SENSORS, TICKING_SENSOR, SensorPublishers


@dataclass(frozen=True)
class FakeReadout:
    deflection_m: float = 1e-3
    temperature_c: float | None = 40.0
    power_w: float = 0.5
    voltage_v: float = 3.0
    current_a: float = 0.1


class RecordingPublisher:
    """Stands in for an rclpy publisher: the bytes published on every topic, in one list, in order."""

    def __init__(self, sent: list[tuple[str, bytes]], topic: str) -> None:
        self._sent, self.topic = sent, topic

    def publish(self, data: bytes) -> None:
        self._sent.append((self.topic, data))


def _published(readout: FakeReadout, ticking_first: bool) -> list[tuple[str, bytes]]:
    sent: list[tuple[str, bytes]] = []
    publishers = SensorPublishers(lambda _type, topic, _qos: RecordingPublisher(sent, topic),
                                  ticking_first=ticking_first)
    publishers.publish((7, 500), readout)
    return sent


def test_in_lockstep_the_ticking_sensor_goes_last_so_its_tick_sees_the_whole_sample():
    assert [topic for topic, _ in _published(FakeReadout(), ticking_first=False)] == [s.topic for s in SENSORS]
    assert SENSORS[-1].name == TICKING_SENSOR


@pytest.mark.parametrize("temperature", [40.0, None])
def test_in_real_time_the_ticking_sensor_goes_first_and_the_rest_keep_their_order(temperature):
    topics = [topic for topic, _ in _published(FakeReadout(temperature_c=temperature), ticking_first=True)]
    ticking = next(s.topic for s in SENSORS if s.name == TICKING_SENSOR)
    rest = [s.topic for s in SENSORS if s.name != TICKING_SENSOR and (temperature is not None or not s.optional)]
    assert topics == [ticking, *rest]


def test_either_order_publishes_the_same_messages():
    readout = FakeReadout()
    by_topic = [dict(_published(readout, ticking_first=first)) for first in (False, True)]
    assert by_topic[0] == by_topic[1]
    deflection_sensor = next(s for s in SENSORS if s.name == "deflection")
    deflection = deserialize_message(by_topic[0][deflection_sensor.topic], message_class(deflection_sensor.type_name))
    assert (deflection.header.stamp.sec, deflection.header.stamp.nanosec) == (7, 500)
    assert deflection.deflection == readout.deflection_m

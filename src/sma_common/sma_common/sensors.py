"""The sensors of the design in one table. Each row: the controller's name for the sensor, its
topic and message type, its frame, and which message field carries which value of a readout.

Everything about the sensors derives from `SENSORS`: the simulator's and the bridge's publishers
(`SensorPublishers`), the MPC's subscriptions and its in-process hand-over (`SampleSink`), the
recorder's topics and the bag reader's fields. Adding a sensor is a row here, an attribute of
`Readout` (and of what produces it), and a field of the controller's `Measurements`
(docs/architecture.md, "Add a sensor").
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol

from . import topics
from .cdr import MessageWriter
from .message_types import message_class

WIRE_FRAME, LASER_FRAME = "sma_wire", "laser_sensor"  # the sensors' header.frame_id

Stamp = tuple[int, int]  # (sec, nanosec)


class Readout(Protocol):
    """What the sensors read at one sample, in SI units: the simulator's `PlantOutput`, the
    bridge's calibrated `Reading`. None: the rig has no such channel."""

    @property
    def deflection_m(self) -> float: ...

    @property
    def temperature_c(self) -> float | None: ...

    @property
    def power_w(self) -> float: ...

    @property
    def voltage_v(self) -> float: ...

    @property
    def current_a(self) -> float: ...


# A whole sample handed over in one process (sim_mpc, bridge_mpc): take_sample(stamp [ns], readout).
SampleSink = Callable[[int, Readout], None]


@dataclass(frozen=True)
class Sensor:
    name: str  # the controller's name for it: a field of `Measurements`
    topic: str
    type_name: str  # package/msg/Name: begins with a std_msgs/Header and the float64 the controller reads
    frame_id: str
    fields: Mapping[str, str]  # message field -> `Readout` attribute; the first is the controller's value
    constants: Mapping[str, Any] = field(default_factory=dict)  # fields always written the same
    optional: bool = False  # a rig may not have it (its readout's value is None)

    @property
    def value_attribute(self) -> str:
        """The `Readout` attribute of the value the controller reads."""
        return next(iter(self.fields.values()))


# In publication order in lockstep and in a hand-over in one process: the deflection last, so that
# the tick it makes due sees the whole sample. In real time it goes first (`SensorPublishers`).
SENSORS: tuple[Sensor, ...] = (
    Sensor("temperature", topics.WIRE_TEMPERATURE, "sensor_msgs/msg/Temperature", WIRE_FRAME,
           {"temperature": "temperature_c"}, {"variance": 0.0}, optional=True),
    Sensor("power", topics.WIRE_POWER, "sma_interfaces/msg/WirePower", WIRE_FRAME,
           {"power": "power_w", "voltage": "voltage_v", "current": "current_a"}),
    Sensor("deflection", topics.TIP_DEFLECTION, "sma_interfaces/msg/TipDeflection", LASER_FRAME,
           {"deflection": "deflection_m"}),
)
TICKING_SENSOR = "deflection"  # a controller ticks on its reading; a command answers its stamp
SENSOR_TOPICS = tuple(sensor.topic for sensor in SENSORS)
SENSOR_TYPES = {sensor.topic: sensor.type_name for sensor in SENSORS}
SENSOR_FIELDS = {sensor.topic: tuple(sensor.fields) for sensor in SENSORS}  # what a bag's reader takes


class SensorPublishers:
    """A producer's publisher of each of its sensors, writing each message as bytes (cdr.py).

    With `ticking_first` (real time) the ticking sensor's message goes out before the others: a
    controller that needs no thermal reading to tick answers it while the rest are still being
    published, and one that does waits for them anyway (the MPC's `SampleGate` takes a sample's
    readings in any order). Two processes at 1 kHz answered 50-60 us sooner at the median
    (docs/performance.md, "The loop")."""

    def __init__(self, create_publisher: Callable[[Any, str, Any], Any], sensors: tuple[Sensor, ...] = SENSORS,
                 ticking_first: bool = False) -> None:
        self.publishers: dict[str, Any] = {}
        self._outputs: list[tuple[Callable[[bytes], None], MessageWriter, Sensor]] = []
        for sensor in sensors:
            msg_type = message_class(sensor.type_name)
            publisher = self.publishers[sensor.name] = create_publisher(msg_type, sensor.topic, topics.STREAM_QOS)
            self._outputs.append((publisher.publish, MessageWriter(msg_type), sensor))
        if ticking_first:
            self._outputs.sort(key=lambda output: output[2].name != TICKING_SENSOR)  # stable: the rest keep order

    def publish(self, stamp: Stamp, readout: Readout) -> None:
        """One message per sensor the readout has a value of, stamped `stamp`, in table order (the
        ticking sensor first with `ticking_first`)."""
        for publish, write, sensor in self._outputs:
            values = {name: getattr(readout, attribute) for name, attribute in sensor.fields.items()}
            if sensor.optional and values[next(iter(values))] is None:
                continue  # no such channel at this sample
            publish(write(header=(stamp, sensor.frame_id), **values, **sensor.constants))

    def subscription_count(self) -> int:
        """Subscribers of the sensor with the fewest."""
        return int(min(publisher.get_subscription_count() for publisher in self.publishers.values()))

"""What the controller reads each tick: one record with the latest reading of every sensor. No ROS here.

A sensor is a field of `Measurements`: adding one (wire current, a second temperature) means a
field here, its plausible range in `plausibility.py`, and its producers (the node's subscription,
the closed loop, replay).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, fields
from operator import attrgetter
from typing import NamedTuple


class Reading(NamedTuple):
    """One measurement and when it was taken [s, on the controller's clock]."""

    value: float
    stamp_s: float


@dataclass(frozen=True)
class Measurements:
    """The latest reading of each sensor; None where none was received (or it was rejected)."""

    deflection: Reading | None = None  # tip deflection [m]
    temperature: Reading | None = None  # wire temperature [degC]
    power: Reading | None = None  # electrical power into the wires [W]

    def items(self) -> Iterator[tuple[str, Reading | None]]:
        """(sensor name, reading) for every sensor, in field order."""
        return zip(SENSOR_FIELDS, self.readings(), strict=True)

    def readings(self) -> tuple[Reading | None, ...]:
        """Every sensor's reading, in field order (one C call: the tick reads them all)."""
        return _READINGS(self)

    @classmethod
    def at(cls, now_s: float, deflection_m: float, temperature_c: float, power_w: float) -> Measurements:
        """All three sensors read at `now_s` (a simulated or replayed sample)."""
        return cls(Reading(deflection_m, now_s), Reading(temperature_c, now_s), Reading(power_w, now_s))


SENSOR_FIELDS = tuple(field.name for field in fields(Measurements))
_READINGS = attrgetter(*SENSOR_FIELDS)
THERMAL_SENSORS = ("temperature", "power")

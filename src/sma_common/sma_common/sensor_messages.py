"""The sensor messages of the design (tip_deflection, wire_temperature, wire_power) as the
simulator and the hardware bridge publish them: serialized, for `publish(bytes)` (see cdr.py)."""

from __future__ import annotations

from sensor_msgs.msg import Temperature

from sma_interfaces.msg import TipDeflection, WirePower

from .cdr import MessageWriter

WIRE_FRAME, LASER_FRAME = "sma_wire", "laser_sensor"  # the sensors' header.frame_id

Stamp = tuple[int, int]  # (sec, nanosec)


class SensorMessages:
    def __init__(self) -> None:
        self._deflection = MessageWriter(TipDeflection)
        self._temperature = MessageWriter(Temperature)
        self._power = MessageWriter(WirePower)

    def deflection(self, stamp: Stamp, deflection_m: float) -> bytes:
        return self._deflection(header=(stamp, LASER_FRAME), deflection=deflection_m)

    def temperature(self, stamp: Stamp, temperature_c: float) -> bytes:
        return self._temperature(header=(stamp, WIRE_FRAME), temperature=temperature_c, variance=0.0)

    def power(self, stamp: Stamp, power_w: float, voltage_v: float, current_a: float) -> bytes:
        return self._power(header=(stamp, WIRE_FRAME), power=power_w, voltage=voltage_v, current=current_a)

"""When a tick is due. No ROS here.

The MPC node ticks once per complete sample, so that a lockstep run, whose three measurements of a
sample arrive on three topics in any order, is deterministic; and at most once per half period of
sample time, so that no flood of messages makes it tick faster than the plant is sampled. A
reading whose stamp is not finite, or lies further ahead of the node's clock than the tolerance,
is dropped on arrival (and counted): one bad stamp never hides the good samples after it. A reading
no newer than the one held is dropped too (a repeat, or late): it can neither replace newer data
nor make a tick due, so a flood of repeated stamps costs almost nothing.
"""

from __future__ import annotations

import math
from dataclasses import replace

from .measurements import THERMAL_SENSORS, Measurements, Reading

MIN_TICK_SPACING = 0.5  # of a period, between the stamps of two ticked samples (absorbs stamp jitter)


class SampleGate:
    """The latest accepted reading of each sensor, and whether they make a new sample to tick on."""

    def __init__(self, period_s: float, future_tolerance_s: float, thermal_needed: bool) -> None:
        self._min_spacing_s = MIN_TICK_SPACING * period_s
        self._future_tolerance_s = future_tolerance_s
        self._thermal_needed = thermal_needed
        self.reset()

    def reset(self) -> None:
        """Forget what was received (on activation: a sample from before gets no tick)."""
        self.measurements = Measurements()
        self.rejected_stamps = 0
        self._ticked_stamp_s = -math.inf  # the deflection stamp of the last tick
        self._ticked_thermal_s = dict.fromkeys(THERMAL_SENSORS, -math.inf)  # and the thermal ones

    def retune(self, future_tolerance_s: float, thermal_needed: bool) -> None:
        """New settings (a live parameter change); what the gate holds stays."""
        self._future_tolerance_s, self._thermal_needed = future_tolerance_s, thermal_needed

    def receive(self, sensor: str, reading: Reading, now_s: float) -> bool:
        """Hold `reading` as `sensor`'s latest; False when it is not newer than the one held, or
        (counted) when its stamp is refused."""
        held = getattr(self.measurements, sensor)
        if held is not None and reading.stamp_s <= held.stamp_s:
            return False
        if not (math.isfinite(reading.stamp_s) and reading.stamp_s <= now_s + self._future_tolerance_s):
            self.rejected_stamps += 1
            return False
        self.measurements = replace(self.measurements, **{sensor: reading})
        return True

    def tick_due(self) -> bool:
        """A deflection at least MIN_TICK_SPACING periods newer than the last one ticked on, and (when
        thermal limits need them) a temperature and a power each of that same sample (stamped less
        than MIN_TICK_SPACING periods before it, or after) or newer than the one ticked on. In
        lockstep that is the same sample's; under a flood of new deflection stamps, the plant's own
        thermal readings of the period still make one tick due."""
        deflection = self.measurements.deflection
        if deflection is None or deflection.stamp_s < self._ticked_stamp_s + self._min_spacing_s:
            return False
        if not self._thermal_needed:
            return True
        same_sample_from = deflection.stamp_s - self._min_spacing_s
        for name in THERMAL_SENSORS:
            reading = getattr(self.measurements, name)
            if reading is None or reading.stamp_s <= min(same_sample_from, self._ticked_thermal_s[name]):
                return False
        return True

    def mark_ticked(self) -> None:
        """The held sample has had its tick."""
        if self.measurements.deflection is not None:
            self._ticked_stamp_s = self.measurements.deflection.stamp_s
        for name in THERMAL_SENSORS:
            reading = getattr(self.measurements, name)
            if reading is not None:
                self._ticked_thermal_s[name] = reading.stamp_s

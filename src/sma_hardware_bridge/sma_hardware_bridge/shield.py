"""The bridge's shield: what voltage the wire may have, trusting neither controller nor device. No ROS.

The safe state of a heated SMA wire is 0 V. The shield holds the last valid command, clamped to
the rig's own limits (which may be tighter than the MPC's), and trips to 0 V:
- on a command that is not finite, malformed, older than the last one accepted (out of order),
  stamped further back than `max_command_age_periods` (stale) or ahead of the clock by more than
  `future_tolerance_periods`; the next valid command drives again;
- when no valid command has come for `watchdog_periods` (a dead, stalled or flooded controller);
- above the measured temperature cutoff (or on a non-finite reading), latched until
  `reenable_readings` readings in a row are below `reenable_c` (and, with a wire model, the
  model agrees);
- with a wire model (`wire_guard.WireGuard`, fed only by the voltages written): when the modelled
  wire passes the cutoff, or the temperature channel reads far below the model for long
  (MODEL_OVER_TEMPERATURE, SENSOR_DISAGREES), latched as the guard says;
- while more than one publisher of voltage_command is matched (`several_sources`), until one is left;
- on request (`trip`): deactivation, shutdown, a signal, an I/O error.
Every trip is counted by reason; `trips` is the running total the node publishes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum

from sma_beam_model.errors import ConfigError
from sma_beam_model.settings import check_ranges, setting
from sma_beam_model.wire_guard import GuardTrip, WireGuard


class Trip(IntEnum):
    NONE = 0
    NON_FINITE = 1
    MALFORMED = 2
    OUT_OF_ORDER = 3
    STALE_STAMP = 4
    FUTURE_STAMP = 5
    WATCHDOG = 6
    OVER_TEMPERATURE = 7
    STOPPED = 8  # deactivate, cleanup, shutdown, a signal
    IO_ERROR = 9  # the device failed or fell silent, or the controller in this process failed
    SEVERAL_SOURCES = 10  # more than one publisher of voltage_command: none is obeyed
    MODEL_OVER_TEMPERATURE = 11  # the wire model, fed by the voltages applied, passed the cutoff
    SENSOR_DISAGREES = 12  # the temperature channel reads far below the wire model, or implausibly high


_GUARD_TRIPS = {GuardTrip.MODEL_OVER_TEMPERATURE: Trip.MODEL_OVER_TEMPERATURE,
                GuardTrip.SENSOR_DISAGREES: Trip.SENSOR_DISAGREES}


@dataclass(frozen=True, kw_only=True)
class ShieldLimits:
    voltage_min_v: float = setting(-8.0, "The rig's lowest amplifier voltage; commands are clamped to it",
                                   unit="V", low=-100.0, high=0.0, read_only=True)
    voltage_max_v: float = setting(8.0, "The rig's highest amplifier voltage; commands are clamped to it",
                                   unit="V", low=0.0, high=100.0, read_only=True)
    cutoff_c: float = setting(60.0, "Measured wire temperature above which the wire gets 0 V, latched",
                              unit="degC", low=0.0, high=200.0, read_only=True)
    reenable_c: float = setting(55.0, "The latch opens again below this temperature", unit="degC",
                                low=0.0, high=200.0, read_only=True)
    watchdog_periods: int = setting(3, "0 V when no valid command came for this many sample periods",
                                    low=1, high=1000, read_only=True)
    max_command_age_periods: int = setting(3, "A command answering a sample older than this many periods is "
                                           "stale: 0 V", low=1, high=1000, read_only=True)
    future_tolerance_periods: int = setting(2, "A command stamped further ahead of the clock than this many "
                                            "periods is refused: 0 V", low=0, high=1000, read_only=True)
    reenable_readings: int = setting(10, "Readings in a row below reenable_c that open the over-temperature "
                                     "latch", low=1, high=100000, read_only=True)

    def __post_init__(self) -> None:
        check_ranges(self)
        if self.reenable_c > self.cutoff_c:
            raise ConfigError("reenable_c", f"{self.reenable_c} degC is above the cutoff {self.cutoff_c} degC")


class Shield:
    def __init__(self, limits: ShieldLimits, period_s: float, guard: WireGuard | None = None) -> None:
        self.limits, self.period_s, self.guard = limits, period_s, guard
        self.trips: dict[Trip, int] = {}
        self.clamped = 0  # commands clamped to the rig's limits
        self.last_trip = Trip.NONE
        self.latched = False  # over temperature
        self.several_sources = False
        self._below_reenable = 0  # readings in a row below reenable_c
        self._applied_v = 0.0  # what the wire has had ...
        self._applied_since_s: float | None = None  # ... since when
        self._voltage_v = 0.0
        self._last_stamp_s = -math.inf
        self._last_command_s = -math.inf  # when the last valid command came (the shield's clock)

    def command(self, voltage_v: float, stamp_s: float, now_s: float) -> Trip:
        """A command from the controller, answering the sample stamped `stamp_s`: Trip.NONE when
        accepted, else the trip it caused (0 V held)."""
        if self.several_sources:
            return Trip.SEVERAL_SOURCES  # counted once, when the second source came
        reason = self._refusal(voltage_v, stamp_s, now_s)
        if reason is not Trip.NONE:
            return self.trip(reason)
        bounded = min(max(voltage_v, self.limits.voltage_min_v), self.limits.voltage_max_v)
        self.clamped += bounded != voltage_v
        self._voltage_v, self._last_stamp_s, self._last_command_s = bounded, stamp_s, now_s
        return Trip.NONE

    def _refusal(self, voltage_v: float, stamp_s: float, now_s: float) -> Trip:
        if not (math.isfinite(voltage_v) and math.isfinite(stamp_s)):
            return Trip.NON_FINITE
        if stamp_s < self._last_stamp_s:
            return Trip.OUT_OF_ORDER
        if now_s - stamp_s > self.limits.max_command_age_periods * self.period_s:
            return Trip.STALE_STAMP
        if stamp_s - now_s > self.limits.future_tolerance_periods * self.period_s:
            return Trip.FUTURE_STAMP
        return Trip.NONE

    def malformed(self) -> Trip:
        return self.trip(Trip.MALFORMED)

    def temperature(self, temperature_c: float, now_s: float) -> None:
        """A measured wire temperature: latch above the cutoff, open after a run of readings
        below the re-enable level (with the wire model agreeing)."""
        if self.guard is not None:
            self._guard_trip(self.guard.reading(temperature_c, now_s))
        if not math.isfinite(temperature_c) or temperature_c > self.limits.cutoff_c:
            self._below_reenable = 0
            if not self.latched:
                self.latched = True
                self.trip(Trip.OVER_TEMPERATURE)
            return
        self._below_reenable = self._below_reenable + 1 if temperature_c < self.limits.reenable_c else 0
        model_agrees = self.guard is None or self.guard.latched is None
        if self.latched and self._below_reenable >= self.limits.reenable_readings and model_agrees:
            self.latched = False

    def applied(self, voltage_v: float, now_s: float) -> None:
        """`voltage_v` is on the wire from `now_s` on: the wire model integrates what it had until now."""
        if self.guard is not None and self._applied_since_s is not None:
            self._guard_trip(self.guard.applied(self._applied_v, max(now_s - self._applied_since_s, 0.0)))
        self._applied_v, self._applied_since_s = voltage_v, now_s

    def _guard_trip(self, trip: GuardTrip | None) -> None:
        if trip is not None:
            self.trip(_GUARD_TRIPS[trip])

    def command_sources(self, several: bool) -> None:
        """More than one command publisher: 0 V, held until one is left."""
        if several and not self.several_sources:
            self.trip(Trip.SEVERAL_SOURCES)
        self.several_sources = several

    def output(self, now_s: float) -> float:
        """The voltage the wire may have now."""
        if self._voltage_v != 0.0 and now_s - self._last_command_s > self.limits.watchdog_periods * self.period_s:
            self.trip(Trip.WATCHDOG)
        if self.latched or self.several_sources or (self.guard is not None and self.guard.latched is not None):
            return 0.0
        return self._voltage_v

    def trip(self, reason: Trip) -> Trip:
        """0 V until the next valid command (or, over temperature, until the latch opens)."""
        self._voltage_v = 0.0
        self.trips[reason] = self.trips.get(reason, 0) + 1
        self.last_trip = reason
        return reason

    def total_trips(self) -> int:
        return sum(self.trips.values())

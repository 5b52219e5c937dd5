"""The bridge's shield: what voltage the wire may have, trusting neither controller nor device. No ROS.

The safe state of a heated SMA wire is 0 V. The shield holds the last valid command, clamped to
the rig's own limits (which may be tighter than the MPC's), and trips to 0 V:
- on a command that is not finite, malformed, older than the last one accepted (out of order),
  stamped further back than `max_command_age_periods` (stale) or ahead of the clock by more than
  `future_tolerance_periods`; the next valid command drives again;
- when no valid command has come for `watchdog_periods` (a dead, stalled or flooded controller);
- above the measured temperature cutoff, latched until the temperature is below `reenable_c`;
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

    def __post_init__(self) -> None:
        check_ranges(self)
        if self.reenable_c > self.cutoff_c:
            raise ConfigError("reenable_c", f"{self.reenable_c} degC is above the cutoff {self.cutoff_c} degC")


class Shield:
    def __init__(self, limits: ShieldLimits, period_s: float) -> None:
        self.limits, self.period_s = limits, period_s
        self.trips: dict[Trip, int] = {}
        self.clamped = 0  # commands clamped to the rig's limits
        self.last_trip = Trip.NONE
        self.latched = False  # over temperature
        self.several_sources = False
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

    def temperature(self, temperature_c: float) -> None:
        """A measured wire temperature: latch above the cutoff, open below the re-enable level."""
        if not math.isfinite(temperature_c) or temperature_c > self.limits.cutoff_c:
            if not self.latched:
                self.latched = True
                self.trip(Trip.OVER_TEMPERATURE)
        elif self.latched and temperature_c < self.limits.reenable_c:
            self.latched = False

    def command_sources(self, several: bool) -> None:
        """More than one command publisher: 0 V, held until one is left."""
        if several and not self.several_sources:
            self.trip(Trip.SEVERAL_SOURCES)
        self.several_sources = several

    def output(self, now_s: float) -> float:
        """The voltage the wire may have now."""
        if self._voltage_v != 0.0 and now_s - self._last_command_s > self.limits.watchdog_periods * self.period_s:
            self.trip(Trip.WATCHDOG)
        return 0.0 if self.latched or self.several_sources else self._voltage_v

    def trip(self, reason: Trip) -> Trip:
        """0 V until the next valid command (or, over temperature, until the latch opens)."""
        self._voltage_v = 0.0
        self.trips[reason] = self.trips.get(reason, 0) + 1
        self.last_trip = reason
        return reason

    def total_trips(self) -> int:
        return sum(self.trips.values())

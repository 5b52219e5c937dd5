"""A thermal limit on the wires that does not trust the temperature sensor, as a motor drive's
I²t protection does not trust the motor's thermistor.

`WireGuard` integrates both wires' Joule model (`joule.JouleWires`: u²/R through the rectifier,
eq. 4's heat balance) from the voltage actually applied, nothing else, on the hot side of its
uncertainty: resistance, heat capacity and cooling each `margin` lower than the model's, the
ambient `ambient_margin_k` higher. It latches 0 V
- `MODEL_OVER_TEMPERATURE`: when the modelled hotter wire passes the cutoff, whatever the
  temperature channel says (a stuck, lagging, lying or unplugged sensor);
- `SENSOR_DISAGREES`: where a temperature channel exists, when it reads more than
  `disagreement_k` below the modelled wire for `disagreement_s` (the sensor cannot be believed),
  or above the cutoff + `implausible_margin_k` (no wire reads that and survives).
A plausible reading above the model lifts the model to it (the sensor shows a wire hotter than
modelled: the model was wrong, and the hotter belief is the safe one). A latch opens only once
the model is below `reenable_c` and, with a channel, after
`plausible_readings` readings in a row below `reenable_c` that agree with the model. Only for a
Joule-heated wire (`thermal.kind: joule`): the paper's linear eq. 5 has no wire temperature to
bound (its voltages on a Joule wire of eq. 5's parameters would model 250 degC, see
docs/safety.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

from .joule import JouleWires
from .settings import check_ranges, setting
from .typed_config import require


class GuardTrip(Enum):
    MODEL_OVER_TEMPERATURE = "MODEL_OVER_TEMPERATURE"
    SENSOR_DISAGREES = "SENSOR_DISAGREES"


@dataclass(frozen=True, kw_only=True)
class WireGuardLimits:
    cutoff_c: float = setting(60.0, "The modelled hotter wire above this: 0 V, latched", unit="degC",
                              low=0.0, high=200.0, read_only=True)
    reenable_c: float = setting(55.0, "A latch opens once the model (and the sensor) are below this", unit="degC",
                                low=0.0, high=200.0, read_only=True)
    margin: float = setting(0.05, "The wire model's uncertainty: R, heat capacity and cooling taken this much "
                            "lower (the hot side)", low=0.0, high=0.5, read_only=True)
    ambient_margin_k: float = setting(1.0, "The ambient taken this much warmer than the scenario's", unit="K",
                                      low=0.0, high=20.0, read_only=True)
    disagreement_k: float = setting(10.0, "A temperature reading this far below the model ...", unit="K",
                                    low=0.5, high=100.0, read_only=True)
    disagreement_s: float = setting(0.5, "... for this long: the sensor is not believed, 0 V latched", unit="s",
                                    low=0.0, high=60.0, read_only=True)
    implausible_margin_k: float = setting(50.0, "A reading above the cutoff by this much is implausible: latched",
                                          unit="K", low=0.0, high=500.0, read_only=True)
    plausible_readings: int = setting(10, "Readings in a row below reenable_c, agreeing with the model, that "
                                      "open a latch", low=1, high=100000, read_only=True)

    def __post_init__(self) -> None:
        check_ranges(self)
        require(self.reenable_c < self.cutoff_c, "reenable_c",
                f"{self.reenable_c} degC must be below the cutoff {self.cutoff_c} degC")


class WireGuard:
    def __init__(self, wires: JouleWires, ambient_c: float, start_c: float, limits: WireGuardLimits) -> None:
        self.limits = limits
        self._wires = wires.hot_side(limits.margin)
        self._ambient_c = ambient_c + limits.ambient_margin_k
        start_k = max(start_c - self._ambient_c, 0.0)
        self._wires_k = [start_k, start_k]  # above the guard's ambient: [positive wire, negative wire]
        self.latched: GuardTrip | None = None
        self.trips: dict[GuardTrip, int] = {}
        self.peak_c = self.modelled_c
        self._disagreeing_s = 0.0
        self._plausible_run = 0
        self._last_reading_s: float | None = None

    @property
    def modelled_c(self) -> float:
        """The guard's hotter wire [degC]: never below the true one while the model holds."""
        return self._ambient_c + max(self._wires_k)

    def applied(self, voltage_v: float, duration_s: float) -> GuardTrip | None:
        """`voltage_v` was applied for `duration_s`: both wires stepped exactly (the heating is
        constant over the step). The trip, if this latched one."""
        wires = self._wires
        decay = math.exp(-wires.cooling_per_s * duration_s)
        rise_per_w = (1.0 - decay) / (wires.cooling_per_s * wires.heat_capacity_j_k)
        for wire, half in enumerate((max(voltage_v, 0.0), max(-voltage_v, 0.0))):
            self._wires_k[wire] = self._wires_k[wire] * decay + half * half / wires.resistance_ohm * rise_per_w
        self.peak_c = max(self.peak_c, self.modelled_c)
        if self.modelled_c > self.limits.cutoff_c:
            return self._latch(GuardTrip.MODEL_OVER_TEMPERATURE)
        if self.latched is not None and self.modelled_c < self.limits.reenable_c \
                and self._last_reading_s is None:  # no channel: the model alone opens the latch
            self.latched = None
        return None

    def reading(self, temperature_c: float, now_s: float) -> GuardTrip | None:
        """A temperature reading (the hotter wire's, as the channel measures it) at `now_s`."""
        since = 0.0 if self._last_reading_s is None else now_s - self._last_reading_s
        self._last_reading_s = now_s
        limits = self.limits
        below_model = self.modelled_c - temperature_c if math.isfinite(temperature_c) else math.inf
        self._disagreeing_s = self._disagreeing_s + since if below_model > limits.disagreement_k else 0.0
        implausible = not temperature_c <= limits.cutoff_c + limits.implausible_margin_k
        if implausible or (below_model > limits.disagreement_k and self._disagreeing_s >= limits.disagreement_s):
            self._plausible_run = 0
            return self._latch(GuardTrip.SENSOR_DISAGREES)
        if below_model < 0.0:  # the wire is hotter than modelled: believe the hotter
            self._wires_k = [max(wire, temperature_c - self._ambient_c) for wire in self._wires_k]
            self.peak_c = max(self.peak_c, self.modelled_c)
            below_model = 0.0
        agrees = below_model <= limits.disagreement_k
        self._plausible_run = self._plausible_run + 1 if agrees and temperature_c < limits.reenable_c else 0
        if self.latched is not None and self.modelled_c < limits.reenable_c \
                and self._plausible_run >= limits.plausible_readings:
            self.latched = None
        return None

    def _latch(self, reason: GuardTrip) -> GuardTrip | None:
        if self.latched is not None:
            return None
        self.latched = reason
        self.trips[reason] = self.trips.get(reason, 0) + 1
        return reason

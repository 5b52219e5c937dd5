"""What a sensor can physically read, from the models and the scenario. No ROS here.

A reading outside its range is not a state of this beam and wire but a broken sensor, a unit
mistake or an attack: the controller gives 0 V for that tick and the reading never reaches the
estimator (one absurd value would otherwise steer every later plan).

- deflection: within DEFLECTION_FACTOR times the largest the beam can show, the larger of its
  initial deflection and its resonant response to the largest voltage;
- temperature: from TEMPERATURE_FLOOR_K below ambient (the wire is only ever heated) to
  TEMPERATURE_CEILING_K above the over-temperature cutoff (a hot but real wire still latches);
- power: electrical power U I is never negative; the floor allows a little sensor offset and the
  linear model's excursions, the ceiling is POWER_FACTOR times u_max^2 / R.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from sma_beam_model.deformation import mode_figures
from sma_beam_model.model_file import BeamModels
from sma_beam_model.scenario import Scenario
from sma_beam_model.thermal import POWER
from sma_beam_model.typed_config import require

from .measurements import SENSOR_FIELDS

DEFLECTION_FACTOR = 10.0
TEMPERATURE_FLOOR_K = 20.0
TEMPERATURE_CEILING_K = 50.0
POWER_FACTOR = 2.0
POWER_FLOOR_FRACTION = 0.05  # of u_max^2 / R, below zero


@dataclass(frozen=True)
class PlausibleRange:
    low: float
    high: float

    def __post_init__(self) -> None:
        require(self.low < self.high, "plausible range", f"low {self.low} must be below high {self.high}")

    def __contains__(self, value: float) -> bool:
        return self.low <= value <= self.high


@dataclass(frozen=True)
class Plausibility:
    """One range per sensor field of `Measurements`."""

    deflection: PlausibleRange  # [m]
    temperature: PlausibleRange  # [degC]
    power: PlausibleRange  # [W]

    def __post_init__(self) -> None:
        ranges = [getattr(self, name) for name in SENSOR_FIELDS]
        object.__setattr__(self, "bounds", tuple((r.low, r.high) for r in ranges))

    bounds: tuple[tuple[float, float], ...] = field(init=False, repr=False, compare=False)  # in field order


def plausible_ranges(scenario: Scenario, models: BeamModels, cutoff_c: float) -> Plausibility:
    """The ranges for this scenario's beam and wire, with the over-temperature cutoff in force."""
    c = scenario.controller
    largest_voltage = max(-c.voltage_min_v, c.voltage_max_v)
    figures = mode_figures(models.deformation)
    zeta = figures.damping_ratio
    peak_gain = abs(figures.static_gain_m_v) / (2 * zeta * math.sqrt(1 - zeta**2)) if 0 < zeta < 0.7 \
        else abs(figures.static_gain_m_v)
    deflection = DEFLECTION_FACTOR * max(abs(scenario.initial.deflection_m), peak_gain * largest_voltage)
    power_per_volt = float(models.thermal.B[POWER, 0])  # 2 / R (eq. 5)
    require(power_per_volt > 0, "thermal.B", "P' = (2/R) u needs a positive input gain")
    largest_power = largest_voltage**2 * power_per_volt / 2
    ambient = scenario.ambient_temperature_c
    return Plausibility(
        deflection=PlausibleRange(-deflection, deflection),
        temperature=PlausibleRange(ambient - TEMPERATURE_FLOOR_K, cutoff_c + TEMPERATURE_CEILING_K),
        power=PlausibleRange(-POWER_FLOOR_FRACTION * largest_power, POWER_FACTOR * largest_power))

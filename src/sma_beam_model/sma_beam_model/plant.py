"""Plant models for simulation: the beam and wire that the controller acts on.

`LinearPlant` is the paper's pair of linear models (eq. 29) integrated exactly: a ZOH at the
plant's own step, which may be finer than the controller's period. Sensors add seeded Gaussian
noise. The amplifier current is u / R with the model's wire resistance R = 2 / B_t[0].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .config import require
from .discretize import at_sample_time
from .model_file import BeamModels
from .scenario import Scenario
from .thermal import POWER, TEMPERATURE, above_ambient_k, temperature_c


@dataclass(frozen=True)
class SensorNoise:
    """Standard deviations of the sensors' noise."""

    deflection_m: float = 0.0
    temperature_c: float = 0.0
    power_w: float = 0.0

    def __post_init__(self) -> None:
        for name in ("deflection_m", "temperature_c", "power_w"):
            require(getattr(self, name) >= 0, name, "noise must be >= 0")


@dataclass(frozen=True)
class PlantOutput:
    """What the sensors read now."""

    deflection_m: float
    temperature_c: float
    power_w: float
    voltage_v: float
    current_a: float


class LinearPlant:
    """Deformation and thermal models of eq. 29, advanced exactly under a held voltage."""

    def __init__(self, scenario: Scenario, models: BeamModels, step_s: float, noise: SensorNoise | None = None,
                 seed: int = 0) -> None:
        require(step_s > 0, "plant.step_s", f"must be positive, got {step_s}")
        substeps = scenario.sample_time_s / step_s
        require(abs(substeps - round(substeps)) < 1e-9, "plant.step_s",
                f"must divide the sample time {scenario.sample_time_s} s")
        self.step_s = step_s
        self._deformation = at_sample_time(models.deformation, step_s, "deformation")
        self._thermal = at_sample_time(models.thermal, step_s, "thermal")
        self._resistance_ohm = 2.0 / float(models.thermal.B[POWER, 0])
        self._ambient_c = scenario.ambient_temperature_c
        self._noise = noise or SensorNoise()
        self._rng = np.random.default_rng(seed)
        initial = scenario.initial
        self.deformation_state = np.array([initial.deflection_m, initial.velocity_m_s])
        self.thermal_state = np.array([initial.power_w,
                                       above_ambient_k(scenario.initial_temperature_c, self._ambient_c)])
        self.voltage_v = 0.0
        self.time_s = 0.0

    def advance(self, voltage_v: float, duration_s: float) -> None:
        """Hold `voltage_v` for `duration_s` (a whole number of plant steps)."""
        require(np.isfinite(voltage_v), "voltage", f"must be finite, got {voltage_v}")
        steps = round(duration_s / self.step_s)
        a_d, b_d = self._deformation.A, self._deformation.B[:, 0] * voltage_v
        a_t, b_t = self._thermal.A, self._thermal.B[:, 0] * voltage_v
        for _ in range(steps):
            self.deformation_state = a_d @ self.deformation_state + b_d
            self.thermal_state = a_t @ self.thermal_state + b_t
        self.voltage_v = voltage_v
        self.time_s += steps * self.step_s

    def measure(self) -> PlantOutput:
        """The sensors' readings now, with their noise."""
        noise = self._noise
        deflection = self.deformation_state[0] + noise.deflection_m * self._rng.standard_normal()
        temperature = (temperature_c(self.thermal_state[TEMPERATURE], self._ambient_c)
                       + noise.temperature_c * self._rng.standard_normal())
        power = self.thermal_state[POWER] + noise.power_w * self._rng.standard_normal()
        return PlantOutput(float(deflection), float(temperature), float(power), self.voltage_v,
                           self.voltage_v / self._resistance_ohm)

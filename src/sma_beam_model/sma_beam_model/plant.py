"""Plant models for simulation: the beam and wires that the controller acts on.

Both plants integrate exactly under a held voltage (ZOH at the plant's own step, which may be
finer than the controller's period), and their sensors add seeded Gaussian noise.

- `LinearPlant`: the paper's linear models of eq. 29, exactly as the controller knows them.
- `PhysicalPlant`: Joule heating P = u^2 / R through the rectifier of Sect. 2: the positive half
  of u heats one wire, the negative half the other, each wire with its own first-order thermal
  dynamics (eq. 4 with eq. 29's heat capacity and cooling). The beam is pulled by the heated wire
  with the same force per volt as eq. 29 (so only the thermal physics differ from the model). The
  temperature sensor reads the hotter wire; the power sensor the electrical power U I = u^2 / R.
  (`sma_beam_model.joule` is that thermal model, for the plant and the MPC alike.)

Wire resistance R = 2 / B_t[0] (from P' = (2/R) u); the amplifier current is u / R.

`plant.mismatch` makes the simulated plant differ from the models the controller has (the beam's
static gain, natural frequency and damping ratio; each wire's resistance, heat capacity and
cooling; the ambient): `true_beam`, `true_wires` and `true_ambient_c` are the plant's own, and
the controller sees them only through the sensors. `plant.disturbance` pushes on the plant or its
sensors beside the voltage (a deflection sensor offset, a constant or step force given as the
static deflection it causes, a kick to the tip's velocity at a time, extra measurement noise);
the controller sees that only through the sensors too.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from .discretize import at_sample_time
from .errors import ConfigError
from .joule import JouleWires
from .model_file import BeamModels
from .scenario import PlantDisturbance, PlantKind, PlantMismatch, Scenario, WireMismatch
from .statespace import StateSpace
from .thermal import POWER, TEMPERATURE, above_ambient_k, eq5_model, temperature_c, thermal_figures


@dataclass(frozen=True)
class PlantOutput:
    """What the sensors read now."""

    deflection_m: float
    temperature_c: float
    power_w: float
    voltage_v: float
    current_a: float


class Plant(Protocol):
    step_s: float
    time_s: float

    @property
    def wire_temperatures_c(self) -> np.ndarray: ...

    def advance(self, voltage_v: float, duration_s: float) -> None: ...

    def measure(self) -> PlantOutput: ...


def true_beam(models: BeamModels, mismatch: PlantMismatch) -> StateSpace:
    """The plant's deformation model: eq. 2's with the mismatch's static gain, natural frequency
    and damping ratio errors."""
    errors = (mismatch.deformation_gain, mismatch.natural_frequency, mismatch.damping)
    model = models.deformation
    if not any(errors):
        return model
    a, b = model.A, model.B
    if model.is_discrete or model.n_states != 2 or a[0, 0] != 0 or a[0, 1] != 1 or b[0, 0] != 0:
        raise ConfigError("plant.mismatch", "errors of the beam need its model in eq. 2's structure "
                          "(continuous, x = [q, q'], q'' = -k q - d q' + g u)")
    stiffness, damping, gain = -a[1, 0], -a[1, 1], b[1, 0]
    omega = math.sqrt(stiffness) * (1 + mismatch.natural_frequency)
    ratio = damping / (2 * math.sqrt(stiffness)) * (1 + mismatch.damping)
    static = gain / stiffness * (1 + mismatch.deformation_gain)
    return StateSpace(np.array([[0.0, 1.0], [-omega**2, -2 * ratio * omega]]), np.array([[0.0], [static * omega**2]]),
                      model.C)


def true_wires(models: BeamModels, mismatch: PlantMismatch, step_s: float) -> tuple[JouleWires, JouleWires]:
    """The plant's [positive, negative] wires: eq. 5's parameters with each wire's mismatch."""
    figures = thermal_figures(models.thermal)

    def wire(errors: WireMismatch) -> JouleWires:
        return JouleWires.of(figures.wire_resistance_ohm * (1 + errors.resistance),
                             figures.heat_capacity_j_k * (1 + errors.heat_capacity),
                             (1 + errors.cooling) / figures.time_constant_s, step_s)

    return wire(mismatch.positive_wire), wire(mismatch.negative_wire)


def true_ambient_c(scenario: Scenario) -> float:
    return scenario.ambient_temperature_c + scenario.plant.mismatch.ambient_k


def _true_start_c(scenario: Scenario) -> float:
    """The wires at t = 0: the scenario's initial temperature, or the true ambient."""
    t0 = scenario.initial.temperature_c
    return true_ambient_c(scenario) if t0 is None else t0


# The extra noise of plant.disturbance draws from its own generator, so that the sensors' own noise
# is the same sequence with it as without.
EXTRA_NOISE_SEED_OFFSET = 1_000_003


class _Sensors:
    """Seeded sensor noise, shared by both plants, and the disturbances on the sensors."""

    def __init__(self, scenario: Scenario) -> None:
        settings = scenario.plant
        self._sigma = (settings.deflection_noise_m, settings.temperature_noise_c, settings.power_noise_w)
        self._rng = np.random.default_rng(settings.seed)
        disturbance = settings.disturbance
        self._offset_m = disturbance.sensor_offset_m
        self._extra_sigma = (disturbance.extra_deflection_noise_m, disturbance.extra_temperature_noise_c)
        self._extra_rng = np.random.default_rng(settings.seed + EXTRA_NOISE_SEED_OFFSET) \
            if disturbance.any_noise else None

    def read(self, deflection_m: float, temperature_c: float, power_w: float) -> tuple[float, float, float]:
        noise = self._rng.standard_normal(3) * self._sigma
        deflection_m, temperature_c = deflection_m + noise[0] + self._offset_m, temperature_c + noise[1]
        if self._extra_rng is not None:
            extra = self._extra_rng.standard_normal(2) * self._extra_sigma
            deflection_m, temperature_c = deflection_m + extra[0], temperature_c + extra[1]
        return deflection_m, temperature_c, power_w + noise[2]


class _Beam:
    """The deformation model (eq. 1-3) advanced under a held voltage, and the disturbances on it:
    a force as the voltage of the same static deflection, added from its start; an impulse as a
    jump of the velocity state (x = [q, q'], as the initial state has it) at its time."""

    def __init__(self, scenario: Scenario, models: BeamModels) -> None:
        self.step_s = scenario.plant_step_s
        self._model = at_sample_time(true_beam(models, scenario.plant.mismatch), self.step_s, "deformation")
        self.state = np.array([scenario.initial.deflection_m, scenario.initial.velocity_m_s])
        disturbance = scenario.plant.disturbance
        self._force_v = _force_voltage(self._model, disturbance)
        self._force_start_s = disturbance.force_start_s
        self._impulse_m_s, self._impulse_time_s = disturbance.impulse_m_s, disturbance.impulse_time_s
        self._step = 0  # plant steps taken

    def advance(self, voltage_v: float, steps: int) -> None:
        a, b = self._model.A, self._model.B[:, 0]
        for _ in range(steps):
            now_s = self._step * self.step_s + TIME_ROUNDING_S
            if self._impulse_m_s and now_s >= self._impulse_time_s:
                self.state = self.state + np.array([0.0, self._impulse_m_s])
                self._impulse_m_s = 0.0  # once
            held_v = voltage_v + (self._force_v if now_s >= self._force_start_s else 0.0)
            self.state = a @ self.state + b * held_v
            self._step += 1


TIME_ROUNDING_S = 1e-12  # a disturbance's time against the plant's step count times its step


def _force_voltage(beam: StateSpace, disturbance: PlantDisturbance) -> float:
    """The voltage whose static deflection is the force's: force_static_m / (C (I - A)^-1 B)."""
    if not disturbance.force_static_m:
        return 0.0
    static_gain = float((beam.C @ np.linalg.solve(np.eye(beam.n_states) - beam.A, beam.B))[0, 0])
    return disturbance.force_static_m / static_gain


def _steps(step_s: float, duration_s: float) -> int:
    steps = round(duration_s / step_s)
    if not math.isclose(steps * step_s, duration_s, rel_tol=1e-9, abs_tol=1e-12):
        raise ValueError(f"duration {duration_s} s is not a whole number of plant steps of {step_s} s")
    return steps


def _check_voltage(voltage_v: float) -> None:
    if not math.isfinite(voltage_v):
        raise ValueError(f"voltage must be finite, got {voltage_v}")


class LinearPlant:
    """Deformation and thermal models of eq. 29, advanced exactly under a held voltage."""

    def __init__(self, scenario: Scenario, models: BeamModels) -> None:
        self._beam = _Beam(scenario, models)
        self.step_s = self._beam.step_s
        mismatch = scenario.plant.mismatch
        wire = true_wires(models, mismatch, self.step_s)[0]  # both alike (validated): one thermal state
        thermal = eq5_model(wire.resistance_ohm, wire.heat_capacity_j_k, wire.cooling_per_s) \
            if mismatch.positive_wire.any else models.thermal
        self._thermal = at_sample_time(thermal, self.step_s, "thermal")
        self._resistance_ohm = 2.0 / float(thermal.B[POWER, 0])
        self._ambient_c = true_ambient_c(scenario)
        self._sensors = _Sensors(scenario)
        self.thermal_state = np.array([scenario.initial.power_w,
                                       above_ambient_k(_true_start_c(scenario), self._ambient_c)])
        self.voltage_v = 0.0
        self.time_s = 0.0

    @property
    def deformation_state(self) -> np.ndarray:
        return self._beam.state

    @property
    def wire_temperatures_c(self) -> np.ndarray:
        """Both wires' true temperatures, no sensor between (eq. 5's one temperature for both)."""
        return np.full(2, temperature_c(float(self.thermal_state[TEMPERATURE]), self._ambient_c))

    def advance(self, voltage_v: float, duration_s: float) -> None:
        """Hold `voltage_v` for `duration_s` (a whole number of plant steps)."""
        _check_voltage(voltage_v)
        steps = _steps(self.step_s, duration_s)
        self._beam.advance(voltage_v, steps)
        a, b = self._thermal.A, self._thermal.B[:, 0] * voltage_v
        for _ in range(steps):
            self.thermal_state = a @ self.thermal_state + b
        self.voltage_v = voltage_v
        self.time_s += steps * self.step_s

    def measure(self) -> PlantOutput:
        """The sensors' readings now, with their noise."""
        deflection, temperature, power = self._sensors.read(
            float(self._beam.state[0]), float(temperature_c(self.thermal_state[TEMPERATURE], self._ambient_c)),
            float(self.thermal_state[POWER]))
        return PlantOutput(deflection, temperature, power, self.voltage_v, self.voltage_v / self._resistance_ohm)


class PhysicalPlant:
    """Joule-heated wires behind the rectifier (`joule.JouleWires`); the beam as in eq. 2."""

    def __init__(self, scenario: Scenario, models: BeamModels) -> None:
        self._beam = _Beam(scenario, models)
        self.step_s = self._beam.step_s
        self._wires = true_wires(models, scenario.plant.mismatch, self.step_s)
        self._ambient_c = true_ambient_c(scenario)
        self._sensors = _Sensors(scenario)
        start = above_ambient_k(_true_start_c(scenario), self._ambient_c)
        self.wire_temperatures_k = np.array([start, start])  # above ambient: [positive wire, negative wire]
        self.voltage_v = 0.0
        self.time_s = 0.0

    @property
    def wire_temperatures_c(self) -> np.ndarray:
        """Both wires' true temperatures [positive, negative], no sensor between."""
        return self.wire_temperatures_k + self._ambient_c

    def advance(self, voltage_v: float, duration_s: float) -> None:
        _check_voltage(voltage_v)
        steps = _steps(self.step_s, duration_s)
        self._beam.advance(voltage_v, steps)
        # Each wire by its own parameters (its heating is its half of u).
        self.wire_temperatures_k = np.array([wire.step(self.wire_temperatures_k, voltage_v, steps)[i]
                                             for i, wire in enumerate(self._wires)])
        self.voltage_v = voltage_v
        self.time_s += steps * self.step_s

    def measure(self) -> PlantOutput:
        hottest = float(np.max(self.wire_temperatures_k))
        resistance = self._wires[0 if self.voltage_v >= 0 else 1].resistance_ohm  # the wire the current flows in
        deflection, temperature, power = self._sensors.read(
            float(self._beam.state[0]), float(temperature_c(hottest, self._ambient_c)),
            self.voltage_v**2 / resistance)
        return PlantOutput(deflection, temperature, power, self.voltage_v, self.voltage_v / resistance)


def make_plant(scenario: Scenario, models: BeamModels) -> Plant:
    """The plant the scenario asks for."""
    plants: dict[PlantKind, type[LinearPlant] | type[PhysicalPlant]] = {
        PlantKind.LINEAR: LinearPlant, PlantKind.PHYSICAL: PhysicalPlant}
    return plants[scenario.plant.kind](scenario, models)

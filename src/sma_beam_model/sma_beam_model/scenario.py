"""The scenario file: one experiment's settings, every value overridable with `key=value`.

    format: sma-scenario/1
    name: paper-simulation
    description: ...
    model: paper-eq29          # a shipped model, or a model file path relative to the scenario
    sample_time_s: 0.01        # controller period Ts
    duration_s: 30.0
    ambient_temperature_c: 22.0
    mode: closed_loop          # or chirp: open-loop identification run
    controller: {horizon, output_weight, input_weight, voltage_min_v, voltage_max_v,
                 temperature_min_c, temperature_max_c, power_min_w, power_max_w, soft_state_limits,
                 offset_free}
    thermal: {kind}            # the MPC's thermal model: linear-eq5 (the paper's) or joule
    initial: {deflection_m, velocity_m_s, temperature_c, power_w}
    chirp: {amplitude_v, start_hz, end_hz, wire_limit_c}     # mode chirp only
    plant: {kind, step_s, deflection_noise_m, temperature_noise_c, power_noise_w, seed, amplifier_limit_v,
            wire_guard, mismatch: {deformation_gain, natural_frequency, damping, ambient_k,
                                   positive_wire: {resistance, heat_capacity, cooling}, negative_wire},
            disturbance: {sensor_offset_m, force_static_m, force_start_s, impulse_m_s, impulse_time_s,
                          extra_deflection_noise_m, extra_temperature_noise_c}}
"""

from __future__ import annotations

import enum
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import yaml

from .errors import ConfigError
from .settings import check_ranges, setting
from .typed_config import from_mapping, require, with_overrides
from .wire_guard import WireGuardLimits

FORMAT = "sma-scenario/1"


class Mode(enum.Enum):
    CLOSED_LOOP = "closed_loop"  # MPC run, with the open-loop (u = 0) reference beside it
    CHIRP = "chirp"  # open-loop chirp excitation, recorded for identification


@dataclass(frozen=True, kw_only=True)
class ControllerSettings:
    """The MPC problem: horizon, cost weights and limits (Sect. 3.3-3.5)."""

    horizon: int = setting(10, "Prediction horizon np", unit="ticks", low=1, high=200)
    output_weight: float = setting(1.0, "Q = output_weight * Cd'Cd; 1e6 weighs the deflection in mm",
                                   unit="1/m^2", low=1e-12, high=1e12)
    input_weight: float = setting(1e-4, "R, the weight of u^2 in the cost", unit="1/V^2", low=1e-15, high=1e6)
    voltage_min_v: float = setting(-8.0, "Lower voltage limit, hard", unit="V", low=-100.0, high=0.0)
    voltage_max_v: float = setting(8.0, "Upper voltage limit, hard", unit="V", low=0.0, high=100.0)
    temperature_min_c: float | None = setting(None, "Lower wire temperature limit; NaN (null in a file): none",
                                   unit="degC")
    temperature_max_c: float | None = setting(None, "Upper wire temperature limit; NaN (null in a file): none",
                                   unit="degC")
    power_min_w: float | None = setting(None, "Lower wire power limit; NaN (null in a file): none",
                                   unit="W")
    power_max_w: float | None = setting(None, "Upper wire power limit; NaN (null in a file): none",
                                   unit="W")
    soft_state_limits: bool = setting(True, "Thermal limits as soft constraints with an exact penalty (true) "
                                      "or hard (false)")
    offset_free: bool = setting(False, "Estimate a constant offset of the deflection reading (a sensor offset, a "
                                "constant force) and damp around it, instead of holding it off with a DC "
                                "voltage the wires pay for")

    def __post_init__(self) -> None:
        for name, value in (("voltage_min_v", -self.voltage_min_v), ("voltage_max_v", self.voltage_max_v)):
            require(value >= 0, name, f"must admit 0 V, the wire's safe state (got {getattr(self, name)})")
        check_ranges(self)
        require(self.voltage_min_v < self.voltage_max_v, "voltage_min_v",
                f"must be below voltage_max_v ({self.voltage_min_v} >= {self.voltage_max_v})")
        for low, high in (("temperature_min_c", "temperature_max_c"), ("power_min_w", "power_max_w")):
            lo, hi = getattr(self, low), getattr(self, high)
            if lo is not None and hi is not None:
                require(lo < hi, low, f"must be below {high} ({lo} >= {hi})")

    @property
    def has_thermal_limits(self) -> bool:
        limits = (self.temperature_min_c, self.temperature_max_c, self.power_min_w, self.power_max_w)
        return any(limit is not None for limit in limits)


class ThermalKind(enum.Enum):
    LINEAR_EQ5 = "linear-eq5"  # the paper's eq. 5: P' = (2/R) u, one thermal state [P, T]
    JOULE = "joule"  # P_i = max(+-u, 0)^2 / R per wire through the rectifier (sma_beam_model.joule)


@dataclass(frozen=True, kw_only=True)
class ThermalSettings:
    """The thermal model the MPC predicts its temperature limits with."""

    kind: ThermalKind = ThermalKind.LINEAR_EQ5


@dataclass(frozen=True, kw_only=True)
class InitialState:
    """The beam and wire at t = 0."""

    deflection_m: float = 0.0
    velocity_m_s: float = 0.0
    temperature_c: float | None = None  # None: ambient
    power_w: float = 0.0


# A shaped chirp's envelope aims this far below wire_limit_c: room for the ripple of each half
# period's heating about the mean (excitation.py).
CHIRP_RIPPLE_MARGIN_K = 1.0


@dataclass(frozen=True, kw_only=True)
class Chirp:
    """Linear chirp excitation u(t) = a sin(2 pi (f0 t + (f1 - f0) t^2 / (2 T))) over the run. On
    Joule-heated wires (the physical plant) its amplitude is scheduled to keep both wires below
    `wire_limit_c` (excitation.py)."""

    amplitude_v: float = 8.0
    start_hz: float = 1.0
    end_hz: float = 15.0
    wire_limit_c: float = 55.0  # Joule-heated wires: the hotter modelled wire stays below this

    def __post_init__(self) -> None:
        require(self.amplitude_v > 0, "amplitude_v", f"must be positive, got {self.amplitude_v}")
        require(0 < self.start_hz < self.end_hz, "start_hz",
                f"must be positive and below end_hz ({self.start_hz}, {self.end_hz})")
        cutoff_c = WireGuardLimits().cutoff_c
        require(math.isfinite(self.wire_limit_c) and self.wire_limit_c < cutoff_c, "wire_limit_c",
                f"must be below the wire guard's cutoff {cutoff_c:g} degC (a chirp up to it would trip the guard), "
                f"got {self.wire_limit_c}")

    def sine(self, time_s: float, duration_s: float) -> float:
        """The sweep from start_hz to end_hz over `duration_s` at unit amplitude."""
        sweep = (self.end_hz - self.start_hz) * time_s * time_s / (2 * duration_s)
        return math.sin(2 * math.pi * (self.start_hz * time_s + sweep))

    def voltage_v(self, time_s: float, duration_s: float) -> float:
        """u(t) of the unshaped chirp."""
        return self.amplitude_v * self.sine(time_s, duration_s)


class PlantKind(enum.Enum):
    LINEAR = "linear"  # the paper's linear models of eq. 29, as the controller knows them
    PHYSICAL = "physical"  # Joule heating u^2/R through the rectifier, one thermal model per wire


def _relative_error(owner: object, name: str) -> None:
    value = getattr(owner, name)
    require(math.isfinite(value) and -0.9 <= value <= 10.0, name,
            f"must be a relative error from -0.9 to 10 (-0.2: 20 % less than the model), got {value}")


@dataclass(frozen=True, kw_only=True)
class WireMismatch:
    """How one true wire differs from the model's (relative errors: -0.2 is 20 % less)."""

    resistance: float = 0.0
    heat_capacity: float = 0.0
    cooling: float = 0.0  # h_c A_c / (m_w c_p): the cooling rate

    def __post_init__(self) -> None:
        for name in ("resistance", "heat_capacity", "cooling"):
            _relative_error(self, name)

    @property
    def any(self) -> bool:
        return any((self.resistance, self.heat_capacity, self.cooling))


@dataclass(frozen=True, kw_only=True)
class PlantMismatch:
    """How the simulated plant differs from the model the controller has: the MPC sees it only
    through the plant's sensors. Relative errors (-0.2: 20 % less than the model) and an offset."""

    deformation_gain: float = 0.0  # the beam's static deflection per volt
    natural_frequency: float = 0.0
    damping: float = 0.0  # the damping ratio
    positive_wire: WireMismatch = WireMismatch()  # heated by u > 0
    negative_wire: WireMismatch = WireMismatch()
    ambient_k: float = 0.0  # the true ambient against the scenario's ambient_temperature_c

    def __post_init__(self) -> None:
        for name in ("deformation_gain", "natural_frequency", "damping"):
            _relative_error(self, name)
        require(math.isfinite(self.ambient_k) and abs(self.ambient_k) <= 50.0, "ambient_k",
                f"must be an offset within +-50 K, got {self.ambient_k}")


@dataclass(frozen=True, kw_only=True)
class PlantDisturbance:
    """What pushes on the simulated plant beside the voltage, or on its sensors: the MPC sees it
    only through the sensors."""

    sensor_offset_m: float = 0.0  # added to every deflection reading
    force_static_m: float = 0.0  # a force on the beam, as the static deflection it gives
    force_start_s: float = 0.0  # the force acts from then on: 0 constant, later a step
    impulse_m_s: float = 0.0  # a kick to the tip's velocity ...
    impulse_time_s: float = 0.0  # ... at this time
    extra_deflection_noise_m: float = 0.0  # measurement noise beyond the sensor's, standard deviation
    extra_temperature_noise_c: float = 0.0

    def __post_init__(self) -> None:
        for name, bound in (("sensor_offset_m", 0.1), ("force_static_m", 0.1), ("impulse_m_s", 10.0)):
            value = getattr(self, name)
            require(math.isfinite(value) and abs(value) <= bound, name, f"must be within +-{bound}, got {value}")
        for name in ("force_start_s", "impulse_time_s", "extra_deflection_noise_m", "extra_temperature_noise_c"):
            value = getattr(self, name)
            require(math.isfinite(value) and value >= 0, name, f"must be >= 0, got {value}")

    @property
    def any_noise(self) -> bool:
        return bool(self.extra_deflection_noise_m or self.extra_temperature_noise_c)


@dataclass(frozen=True, kw_only=True)
class PlantSettings:
    """The simulated plant and its sensors."""

    kind: PlantKind = PlantKind.LINEAR
    step_s: float | None = None  # integration step; None: the sample time. Must divide it.
    deflection_noise_m: float = 0.0  # sensor noise, standard deviations
    temperature_noise_c: float = 0.0
    power_noise_w: float = 0.0
    seed: int = 0
    # The simulated amplifier's range (±), as a real amplifier clips; None: the controller's ±V.
    amplifier_limit_v: float | None = None
    # The physical plant's amplifier guards the wires with their model (wire_guard.py); off only to
    # test the other layers of protection alone.
    wire_guard: bool = True
    mismatch: PlantMismatch = PlantMismatch()
    disturbance: PlantDisturbance = PlantDisturbance()

    def __post_init__(self) -> None:
        if self.kind is PlantKind.LINEAR:
            require(self.mismatch.positive_wire == self.mismatch.negative_wire, "mismatch.negative_wire",
                    "the linear plant has one thermal state (eq. 5): both wires' mismatch must be the same")
        if self.amplifier_limit_v is not None:
            require(math.isfinite(self.amplifier_limit_v) and self.amplifier_limit_v > 0, "amplifier_limit_v",
                    f"must be a positive voltage, got {self.amplifier_limit_v}")
        if self.step_s is not None:
            require(math.isfinite(self.step_s) and self.step_s > 0, "step_s",
                    f"must be a positive time in seconds, got {self.step_s}")
        for name in ("deflection_noise_m", "temperature_noise_c", "power_noise_w"):
            value = getattr(self, name)
            require(math.isfinite(value) and value >= 0, name, f"must be >= 0, got {value}")
        require(self.seed >= 0, "seed", f"must be >= 0, got {self.seed}")


@dataclass(frozen=True, kw_only=True)
class Scenario:
    """One experiment of the paper (or the user's), as run by `sma run`."""

    format: str = FORMAT
    name: str
    description: str = ""
    model: str = "paper-eq29"
    sample_time_s: float = setting(description="Controller period Ts; the models are discretised at it", unit="s",
                                   low=1e-5, high=10.0, read_only=True)
    duration_s: float
    ambient_temperature_c: float = setting(22.0, "Ambient temperature; the thermal model's state is the "
                                           "temperature above it", unit="degC", low=-50.0, high=100.0,
                                           read_only=True)
    mode: Mode = Mode.CLOSED_LOOP
    controller: ControllerSettings = ControllerSettings()
    thermal: ThermalSettings = ThermalSettings()
    initial: InitialState = InitialState()
    chirp: Chirp | None = None
    plant: PlantSettings = PlantSettings()

    def __post_init__(self) -> None:
        require(self.format == FORMAT, "format", f"must be {FORMAT!r}, got {self.format!r}")
        check_ranges(self)
        require(math.isfinite(self.duration_s) and self.duration_s >= self.sample_time_s, "duration_s",
                f"must be at least one sample time, got {self.duration_s}")
        step = self.plant_step_s
        require(step <= self.sample_time_s and abs(self.sample_time_s / step - round(self.sample_time_s / step))
                < 1e-6, "plant.step_s", f"must divide the sample time {self.sample_time_s} s, got {step}")
        if self.thermal.kind is ThermalKind.JOULE:
            c = self.controller
            require(c.power_min_w is None and c.power_max_w is None, "controller.power_max_w",
                    "power limits are limits on eq. 5's power state; with thermal.kind joule each wire's power "
                    "is u^2/R, bounded by the voltage limits: set power_min_w and power_max_w to null")
        if self.mode is Mode.CHIRP:
            require(self.chirp is not None, "chirp", "mode chirp needs a chirp section")
            assert self.chirp is not None
            require(self.chirp.end_hz < 0.5 / self.sample_time_s, "chirp.end_hz",
                    f"must be below the Nyquist frequency {0.5 / self.sample_time_s:g} Hz")
            if self.plant.kind is PlantKind.PHYSICAL:
                warmest_ambient_c = self.ambient_temperature_c + WireGuardLimits().ambient_margin_k
                require(self.chirp.wire_limit_c > warmest_ambient_c + CHIRP_RIPPLE_MARGIN_K, "chirp.wire_limit_c",
                        f"{self.chirp.wire_limit_c} degC leaves no room to heat the wires: it must be above "
                        f"{warmest_ambient_c + CHIRP_RIPPLE_MARGIN_K:g} degC (the ambient, the wire guard's ambient "
                        f"margin and the chirp's ripple margin)")

    @property
    def ticks(self) -> int:
        """Controller periods in the run."""
        return round(self.duration_s / self.sample_time_s)

    @property
    def amplifier_limit_v(self) -> float:
        """The simulated amplifier's output range (±): whatever is commanded, it gives no more."""
        if self.plant.amplifier_limit_v is not None:
            return self.plant.amplifier_limit_v
        return max(-self.controller.voltage_min_v, self.controller.voltage_max_v)

    @property
    def plant_step_s(self) -> float:
        return self.sample_time_s if self.plant.step_s is None else self.plant.step_s

    @property
    def initial_temperature_c(self) -> float:
        t0 = self.initial.temperature_c
        return self.ambient_temperature_c if t0 is None else t0


def parse_scenario(data: object, overrides: Mapping[str, object] | None = None) -> Scenario:
    """Validate a scenario mapping, then apply dotted-key overrides (validated the same way)."""
    scenario = from_mapping(Scenario, data)
    return with_overrides(scenario, overrides) if overrides else scenario


def load_scenario_file(path: str | Path, overrides: Mapping[str, object] | None = None) -> Scenario:
    """Read and validate a scenario file; every error names the file and the field."""
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as error:
        raise ConfigError("scenario file", f"cannot be read: {error}", source=path) from None
    try:
        return parse_scenario(data, overrides)
    except ConfigError as error:
        raise error.in_file(path) from None

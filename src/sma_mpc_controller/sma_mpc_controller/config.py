"""The controller's whole configuration: a scenario (its models and MPC problem) plus how to run it."""

from __future__ import annotations

from dataclasses import dataclass, field

from sma_beam_model.model_file import BeamModels
from sma_beam_model.scenario import Scenario, ThermalKind
from sma_beam_model.settings import check_ranges, setting
from sma_beam_model.typed_config import require

from .adaptation import AdaptationSettings
from .estimator import EstimatorSettings
from .plausibility import plausible_ranges
from .qp import QpSettings
from .safety import SafetyLimits
from .solvers import DEFAULT_SOLVER, SOLVERS, VARYING_ROWS_SOLVERS


@dataclass(frozen=True)
class SafetySettings:
    """How the safety layer is tuned; its voltage limits come from the scenario."""

    stale_after_ticks: int = setting(5, "Measurements older than this many periods give 0 V", unit="ticks",
                                     low=1, high=1000)
    max_shifted_ticks: int = setting(3, "Solver failures in a row bridged by the previous plan before 0 V",
                                     unit="ticks", low=0, high=100)
    over_temperature_cutoff_c: float | None = setting(None, "Hard cutoff: 0 V above it until back below the "
                                                      "upper limit; NaN: upper limit + 5 K (80 degC without one)",
                                                      unit="degC")
    future_stamp_tolerance_ticks: int = setting(2, "Readings stamped further ahead of the node's clock than this "
                                                "many periods are refused", unit="ticks", low=1, high=1000)

    def __post_init__(self) -> None:
        check_ranges(self)


@dataclass(frozen=True)
class HardCeilings:
    """Limits fixed when the controller starts, that no live change of the settings can exceed:
    live limits can only be tighter."""

    voltage_v: float = setting(description="Hard ceiling of |voltage|, fixed at start: no live change of the "
                               "voltage limits can exceed it; NaN: the starting limits", unit="V", low=1e-3,
                               high=100.0, read_only=True, parameter="hard_voltage_limit_v")
    cutoff_c: float = setting(description="Hard ceiling of the over-temperature cutoff, fixed at start; NaN: "
                              "the starting cutoff", unit="degC", read_only=True, parameter="hard_cutoff_c")
    max_data_age_s: float = setting(description="Hard ceiling of the data age, fixed at start: stale_after_ticks "
                                    "* Ts can never exceed it; NaN: the starting value", unit="s", low=1e-6,
                                    high=100.0, read_only=True, parameter="hard_max_data_age_s")

    def __post_init__(self) -> None:
        check_ranges(self)


DEFAULT_CUTOFF_MARGIN_K = 5.0
DEFAULT_CUTOFF_C = 80.0  # no soft upper limit: a NiTi wire's safe maximum, about its A_f + margin
AGE_ROUNDING_S = 1e-12  # stale_after_ticks * Ts against a ceiling given in seconds


@dataclass(frozen=True)
class MpcConfig:
    scenario: Scenario
    models: BeamModels
    solver: str = DEFAULT_SOLVER
    qp: QpSettings = field(default_factory=QpSettings)
    estimator: EstimatorSettings = field(default_factory=EstimatorSettings)
    adaptation: AdaptationSettings = field(default_factory=AdaptationSettings)
    safety: SafetySettings = field(default_factory=SafetySettings)
    ceilings: HardCeilings | None = None  # None: this configuration's own limits are the ceilings

    def __post_init__(self) -> None:
        require(self.solver in SOLVERS, "solver", f"must be one of {', '.join(SOLVERS)}, got {self.solver!r}")
        require(self.scenario.thermal.kind is not ThermalKind.JOULE or self.solver in VARYING_ROWS_SOLVERS, "solver",
                f"{self.solver} is set up for rows that never change, and the Joule model's lower-limit rows change "
                f"every tick; use {' or '.join(sorted(VARYING_ROWS_SOLVERS))} with thermal.kind joule")
        if self.ceilings is not None:
            self._check_against(self.ceilings)
        self.safety_limits()  # validates the cutoff against the limits

    def _requested_cutoff(self) -> tuple[float, float]:
        """The cutoff and release temperature these settings ask for, before any ceiling."""
        c = self.scenario.controller
        cutoff = self.safety.over_temperature_cutoff_c
        if c.temperature_max_c is not None:
            return (c.temperature_max_c + DEFAULT_CUTOFF_MARGIN_K if cutoff is None else cutoff), c.temperature_max_c
        cutoff = DEFAULT_CUTOFF_C if cutoff is None else cutoff
        return cutoff, cutoff - DEFAULT_CUTOFF_MARGIN_K

    def own_ceilings(self) -> HardCeilings:
        """The ceilings these settings would set if the controller started with them."""
        c = self.scenario.controller
        return HardCeilings(voltage_v=max(-c.voltage_min_v, c.voltage_max_v), cutoff_c=self._requested_cutoff()[0],
                            max_data_age_s=self.safety.stale_after_ticks * self.scenario.sample_time_s)

    def _check_against(self, ceilings: HardCeilings) -> None:
        c = self.scenario.controller
        for name, value in (("voltage_min_v", -c.voltage_min_v), ("voltage_max_v", c.voltage_max_v)):
            require(value <= ceilings.voltage_v, name, f"|{value}| V is beyond the hard limit {ceilings.voltage_v} V")
        explicit = self.safety.over_temperature_cutoff_c
        require(explicit is None or explicit <= ceilings.cutoff_c, "over_temperature_cutoff_c",
                f"{explicit} degC is above the hard cutoff {ceilings.cutoff_c} degC")
        age = self.safety.stale_after_ticks * self.scenario.sample_time_s
        require(age <= ceilings.max_data_age_s + AGE_ROUNDING_S, "stale_after_ticks",
                f"{age} s is longer than the hard data-age limit {ceilings.max_data_age_s} s")

    def safety_limits(self) -> SafetyLimits:
        c, ts = self.scenario.controller, self.scenario.sample_time_s
        cutoff, release = self._requested_cutoff()
        if self.ceilings is not None and cutoff > self.ceilings.cutoff_c:
            # A derived cutoff (no upper limit set) never rises above the hard one.
            cutoff, release = self.ceilings.cutoff_c, min(release, self.ceilings.cutoff_c - DEFAULT_CUTOFF_MARGIN_K)
        return SafetyLimits(
            voltage_min_v=c.voltage_min_v, voltage_max_v=c.voltage_max_v,
            stale_after_s=self.safety.stale_after_ticks * ts,
            future_tolerance_s=self.safety.future_stamp_tolerance_ticks * ts,
            max_shifted_ticks=min(self.safety.max_shifted_ticks, c.horizon - 1),
            cutoff_c=cutoff, release_c=release,
            thermal_measurements_required=c.has_thermal_limits,
            plausible=plausible_ranges(self.scenario, self.models, cutoff))

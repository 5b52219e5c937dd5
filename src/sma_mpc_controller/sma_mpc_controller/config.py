"""The controller's whole configuration: a scenario (its models and MPC problem) plus how to run it."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from sma_beam_model.config import require
from sma_beam_model.model_file import BeamModels
from sma_beam_model.scenario import Scenario

from .estimator import EstimatorSettings
from .plausibility import plausible_ranges
from .qp import QpSettings
from .safety import SafetyLimits
from .solvers import DEFAULT_SOLVER, SOLVERS


@dataclass(frozen=True)
class SafetySettings:
    """How the safety layer is tuned; its voltage limits come from the scenario."""

    stale_after_ticks: int = 5  # measurements older than this many periods give 0 V
    max_shifted_ticks: int = 3  # solver failures in a row bridged by the previous plan
    over_temperature_cutoff_c: float | None = None  # None: the soft upper limit + 5 K, or 80 degC
    future_stamp_tolerance_ticks: int = 2  # readings stamped further ahead of the clock give 0 V

    def __post_init__(self) -> None:
        require(1 <= self.stale_after_ticks <= 1000, "stale_after_ticks", "must be 1 to 1000")
        require(0 <= self.max_shifted_ticks <= 100, "max_shifted_ticks", "must be 0 to 100")
        require(1 <= self.future_stamp_tolerance_ticks <= 1000, "future_stamp_tolerance_ticks", "must be 1 to 1000")
        cutoff = self.over_temperature_cutoff_c
        require(cutoff is None or math.isfinite(cutoff), "over_temperature_cutoff_c", "must be finite")


@dataclass(frozen=True)
class HardCeilings:
    """Limits fixed when the controller starts, that no live change of the settings can exceed:
    live limits can only be tighter."""

    voltage_v: float  # largest |u| ever commanded [V]
    cutoff_c: float  # highest over-temperature cutoff [degC]
    max_data_age_s: float  # longest a measurement may be old and still be used [s]

    def __post_init__(self) -> None:
        require(math.isfinite(self.voltage_v) and self.voltage_v > 0, "hard_voltage_limit_v",
                "must be positive and finite")
        require(math.isfinite(self.cutoff_c), "hard_cutoff_c", "must be finite")
        require(math.isfinite(self.max_data_age_s) and self.max_data_age_s > 0, "hard_max_data_age_s",
                "must be positive and finite")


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
    safety: SafetySettings = field(default_factory=SafetySettings)
    ceilings: HardCeilings | None = None  # None: this configuration's own limits are the ceilings

    def __post_init__(self) -> None:
        require(self.solver in SOLVERS, "solver", f"must be one of {', '.join(SOLVERS)}, got {self.solver!r}")
        require(self.qp.slack_linear_weight > 0, "soft_penalty", "must be positive")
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

"""The controller's whole configuration: a scenario (its models and MPC problem) plus how to run it."""

from __future__ import annotations

from dataclasses import dataclass, field

from sma_beam_model.config import require
from sma_beam_model.model_file import BeamModels
from sma_beam_model.scenario import Scenario

from .estimator import EstimatorSettings
from .qp import QpSettings
from .safety import SafetyLimits
from .solvers import SOLVERS


@dataclass(frozen=True)
class SafetySettings:
    """How the safety layer is tuned; its voltage limits come from the scenario."""

    stale_after_ticks: int = 5  # measurements older than this many periods give 0 V
    max_shifted_ticks: int = 3  # solver failures in a row bridged by the previous plan
    over_temperature_cutoff_c: float | None = None  # None: the soft upper limit + 5 K, or 80 degC

    def __post_init__(self) -> None:
        require(1 <= self.stale_after_ticks <= 1000, "stale_after_ticks", "must be 1 to 1000")
        require(0 <= self.max_shifted_ticks <= 100, "max_shifted_ticks", "must be 0 to 100")


DEFAULT_CUTOFF_MARGIN_K = 5.0
DEFAULT_CUTOFF_C = 80.0  # no soft upper limit: a NiTi wire's safe maximum, about its A_f + margin


@dataclass(frozen=True)
class MpcConfig:
    scenario: Scenario
    models: BeamModels
    solver: str = "daqp"
    qp: QpSettings = field(default_factory=QpSettings)
    estimator: EstimatorSettings = field(default_factory=EstimatorSettings)
    safety: SafetySettings = field(default_factory=SafetySettings)

    def __post_init__(self) -> None:
        require(self.solver in SOLVERS, "solver", f"must be one of {', '.join(SOLVERS)}, got {self.solver!r}")
        require(self.qp.slack_linear_weight > 0, "soft_penalty", "must be positive")
        self.safety_limits()  # validates the cutoff against the limits

    def safety_limits(self) -> SafetyLimits:
        c = self.scenario.controller
        cutoff = self.safety.over_temperature_cutoff_c
        if c.temperature_max_c is not None:
            release = c.temperature_max_c
            cutoff = release + DEFAULT_CUTOFF_MARGIN_K if cutoff is None else cutoff
        else:
            cutoff = DEFAULT_CUTOFF_C if cutoff is None else cutoff
            release = cutoff - DEFAULT_CUTOFF_MARGIN_K
        return SafetyLimits(
            voltage_min_v=c.voltage_min_v, voltage_max_v=c.voltage_max_v,
            stale_after_s=self.safety.stale_after_ticks * self.scenario.sample_time_s,
            max_shifted_ticks=min(self.safety.max_shifted_ticks, c.horizon - 1),
            cutoff_c=cutoff, release_c=release,
            thermal_measurements_required=c.has_thermal_limits)

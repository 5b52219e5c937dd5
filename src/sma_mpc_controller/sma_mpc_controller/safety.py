"""The safety layer, outside the solver: whatever the QP path does, the wire gets a safe voltage.

The safe state of a heated SMA wire is 0 V. Never "hold the last output": the wire keeps heating.
Rules, in order:
  1. a non-finite measurement: 0 V;
  2. a needed measurement older than `stale_after_s` (or never received): 0 V;
  3. a measured temperature above the hard cutoff: 0 V, latched until it is back below the release
     temperature (the soft upper limit);
  4. a solver failure (not SOLVED, or a non-finite plan): the previous plan shifted by one tick,
     for at most `max_shifted_ticks` ticks in a row, then 0 V;
  5. otherwise the plan's first voltage;
and every command is clamped to the voltage limits, and replaced by 0 V if it is not finite.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import NamedTuple

from sma_beam_model.config import require
from sma_beam_model.statespace import Matrix

from .status import SolverStatus


class SafetyAction(enum.IntEnum):
    """Values mirror the SAFETY_* constants of sma_interfaces/MpcDiagnostics."""

    NONE = 0
    CLAMPED = 1
    SHIFTED_PLAN = 2
    ZERO_SOLVER_FAILURE = 3
    ZERO_NON_FINITE = 4
    ZERO_STALE_DATA = 5
    ZERO_OVER_TEMPERATURE = 6
    ZERO_INACTIVE = 7


@dataclass(frozen=True)
class SafetyLimits:
    voltage_min_v: float
    voltage_max_v: float
    stale_after_s: float
    max_shifted_ticks: int
    cutoff_c: float  # hard over-temperature cutoff
    release_c: float  # 0 V after a cutoff until the temperature is below this
    thermal_measurements_required: bool  # thermal limits in use: P and T must be fresh

    def __post_init__(self) -> None:
        require(self.voltage_min_v <= 0 <= self.voltage_max_v, "voltage_min_v", "limits must admit 0 V")
        require(self.stale_after_s > 0, "stale_after_ticks", "must be positive")
        require(self.max_shifted_ticks >= 0, "max_shifted_ticks", "must be >= 0")
        require(self.release_c < self.cutoff_c, "over_temperature_cutoff_c",
                f"must be above the release temperature {self.release_c} degC")


def all_finite(values: Matrix) -> bool:
    """True when no entry is NaN or infinite (a sum is cheaper than isfinite().all(); an overflow
    to infinity counts as non-finite, which errs on the safe side)."""
    return math.isfinite(values.sum())


CLAMP_REPORT_TOLERANCE_V = 1e-6  # solver round-off beyond a limit is not reported as clamping


class Reading(NamedTuple):
    """One measurement and when it was taken [s, on the controller's clock]."""

    value: float
    stamp_s: float


class SafetyLayer:
    def __init__(self, limits: SafetyLimits) -> None:
        self.limits = limits
        self._plan: Matrix | None = None
        self._failures = 0
        self.over_temperature = False

    def reset(self) -> None:
        self._plan, self._failures, self.over_temperature = None, 0, False

    def check_inputs(self, now_s: float, deflection: Reading | None, temperature: Reading | None,
                     power: Reading | None) -> SafetyAction | None:
        """Rules 1-3, before any solving: the action that forces 0 V, or None."""
        readings = (deflection, temperature, power)
        for reading in readings:
            if reading is not None and not math.isfinite(reading.value + reading.stamp_s):
                return self._zero(SafetyAction.ZERO_NON_FINITE)
        if not math.isfinite(now_s):
            return self._zero(SafetyAction.ZERO_STALE_DATA)
        oldest_allowed = now_s - self.limits.stale_after_s
        for reading in readings if self.limits.thermal_measurements_required else (deflection,):
            if reading is None or reading.stamp_s < oldest_allowed:
                return self._zero(SafetyAction.ZERO_STALE_DATA)
        if temperature is not None:
            if temperature.value > self.limits.cutoff_c:
                self.over_temperature = True
            elif temperature.value < self.limits.release_c:
                self.over_temperature = False
        if self.over_temperature:
            return self._zero(SafetyAction.ZERO_OVER_TEMPERATURE)
        return None

    def command(self, status: SolverStatus, plan: Matrix) -> tuple[float, SafetyAction]:
        """Rules 4-5 and the clamp: the voltage to publish for a solver's answer."""
        if status is SolverStatus.SOLVED and all_finite(plan):
            self._plan, self._failures = plan.copy(), 0
            voltage, action = float(plan[0]), SafetyAction.NONE
        elif self._plan is not None and self._failures < min(self.limits.max_shifted_ticks, len(self._plan) - 1):
            self._failures += 1
            voltage, action = float(self._plan[self._failures]), SafetyAction.SHIFTED_PLAN
        else:
            return 0.0, self._zero(SafetyAction.ZERO_SOLVER_FAILURE)
        clamped = self.clamp(voltage)
        if not math.isfinite(clamped):
            return 0.0, self._zero(SafetyAction.ZERO_NON_FINITE)
        if abs(clamped - voltage) > CLAMP_REPORT_TOLERANCE_V and action is SafetyAction.NONE:
            action = SafetyAction.CLAMPED
        return clamped, action

    def clamp(self, voltage: float) -> float:
        """`voltage` within the limits; NaN stays NaN (for `command` to replace)."""
        return min(max(voltage, self.limits.voltage_min_v), self.limits.voltage_max_v)

    def _zero(self, action: SafetyAction) -> SafetyAction:
        # A plan made for a voltage we are not applying is no fallback any more.
        self._plan, self._failures = None, 0
        return action

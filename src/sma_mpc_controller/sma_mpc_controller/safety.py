"""The safety layer, outside the solver: whatever the QP path does, the wire gets a safe voltage.

The safe state of a heated SMA wire is 0 V. Never "hold the last output": the wire keeps heating.
Rules, in order:
  0. a sensor topic with more than one publisher (`several_sources`, set by the node): 0 V, as
     long as it lasts (a second publisher's readings cannot be told from the sensor's);
  1. a non-finite reading (value or stamp): 0 V;
  2. a reading stamped further in the future than `future_tolerance_s`: 0 V;
  3. a reading outside its plausible range (`plausibility.py`): 0 V;
  4. a needed reading older than `stale_after_s` (or never received): 0 V;
  5. a measured temperature above the hard cutoff: 0 V, latched until it is back below the release
     temperature (the soft upper limit);
  6. a solver failure (not SOLVED, a non-finite plan, or a plan outside the QP's own limits): the
     previous plan shifted by one tick, for at most `max_shifted_ticks` ticks in a row, then 0 V;
  7. otherwise the plan's first voltage;
and every command is clamped to the voltage limits, and replaced by 0 V if it is not finite.
Rules 0-3 reject the tick's readings: they never reach the estimator. Each rule that acts is
counted in `SafetyCounters` (published with the diagnostics).
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

from sma_beam_model.statespace import Matrix
from sma_beam_model.typed_config import require

from .measurements import SENSOR_FIELDS, THERMAL_SENSORS, Measurements, Reading
from .plausibility import Plausibility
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
    ZERO_IMPLAUSIBLE = 7
    ZERO_BAD_STAMP = 8
    ZERO_SEVERAL_SOURCES = 9

    @property
    def rejects_readings(self) -> bool:
        """Whether the tick's readings are garbage, to be kept from the estimator."""
        return self in _REJECTING


_REJECTING = frozenset({SafetyAction.ZERO_NON_FINITE, SafetyAction.ZERO_BAD_STAMP, SafetyAction.ZERO_IMPLAUSIBLE,
                        SafetyAction.ZERO_SEVERAL_SOURCES})


@dataclass(frozen=True)
class SafetyLimits:
    voltage_min_v: float
    voltage_max_v: float
    stale_after_s: float
    future_tolerance_s: float  # a stamp this far ahead of the controller's clock is still accepted
    max_shifted_ticks: int
    cutoff_c: float  # hard over-temperature cutoff
    release_c: float  # 0 V after a cutoff until the temperature is below this
    thermal_measurements_required: bool  # thermal limits in use: P and T must be fresh
    plausible: Plausibility

    def __post_init__(self) -> None:
        require(self.voltage_min_v <= 0 <= self.voltage_max_v, "voltage_min_v", "limits must admit 0 V")
        require(self.stale_after_s > 0, "stale_after_ticks", "must be positive")
        require(self.future_tolerance_s > 0, "future_stamp_tolerance_ticks", "must be positive")
        require(self.max_shifted_ticks >= 0, "max_shifted_ticks", "must be >= 0")
        require(self.release_c < self.cutoff_c, "over_temperature_cutoff_c",
                f"must be above the release temperature {self.release_c} degC")


@dataclass
class SafetyCounters:
    """Ticks on which each rule acted, since activation (fields mirror MpcDiagnostics)."""

    rejected_non_finite: int = 0
    rejected_bad_stamp: int = 0
    rejected_implausible: int = 0
    stale_data: int = 0
    over_temperature: int = 0
    solver_failures: int = 0
    invalid_solutions: int = 0
    several_sources: int = 0

    def count(self, action: SafetyAction) -> None:
        name = _COUNTED.get(action)
        if name is not None:
            setattr(self, name, getattr(self, name) + 1)


_COUNTED = {SafetyAction.ZERO_NON_FINITE: "rejected_non_finite", SafetyAction.ZERO_BAD_STAMP: "rejected_bad_stamp",
            SafetyAction.ZERO_IMPLAUSIBLE: "rejected_implausible", SafetyAction.ZERO_STALE_DATA: "stale_data",
            SafetyAction.ZERO_OVER_TEMPERATURE: "over_temperature",
            SafetyAction.ZERO_SEVERAL_SOURCES: "several_sources"}


def all_finite(values: Matrix) -> bool:
    """True when no entry is NaN or infinite. A sum of Python floats is a third of the cost of
    numpy's own sum on a vector this short; an overflow to infinity counts as non-finite, which
    errs on the safe side."""
    return math.isfinite(sum(values.tolist()))


CLAMP_REPORT_TOLERANCE_V = 1e-6  # solver round-off beyond a limit is not reported as clamping


class SafetyLayer:
    def __init__(self, limits: SafetyLimits) -> None:
        self.limits = limits
        needed = {"deflection", *(THERMAL_SENSORS if limits.thermal_measurements_required else ())}
        self._needed = tuple(i for i, name in enumerate(SENSOR_FIELDS) if name in needed)  # must be fresh
        self.several_sources = False  # the graph's state, not the run's: a reset keeps it
        self.reset()

    def reset(self) -> None:
        self._plan: Matrix | None = None
        self._failures = 0
        self.over_temperature = False
        self.counters = SafetyCounters()

    def check_inputs(self, now_s: float, measurements: Measurements) -> SafetyAction | None:
        """Rules 0-5, before any solving: the action that forces 0 V, or None."""
        if self.several_sources:
            return self.zero(SafetyAction.ZERO_SEVERAL_SOURCES)
        if not math.isfinite(now_s):
            return self.zero(SafetyAction.ZERO_STALE_DATA)
        readings = measurements.readings()
        fault = self._reading_fault(now_s, readings)
        if fault is not None:
            return self.zero(fault)
        if self._stale(now_s, readings):
            return self.zero(SafetyAction.ZERO_STALE_DATA)
        if self._over_temperature(measurements.temperature):
            return self.zero(SafetyAction.ZERO_OVER_TEMPERATURE)
        return None

    def _reading_fault(self, now_s: float, readings: tuple[Reading | None, ...]) -> SafetyAction | None:
        """Rules 1-3: a non-finite reading first, then a future stamp, then an implausible value."""
        latest_allowed = now_s + self.limits.future_tolerance_s
        future = implausible = False  # rules 2 and 3, acted on once no reading breaks rule 1
        for reading, (low, high) in zip(readings, self.limits.plausible.bounds, strict=True):
            if reading is not None:
                value, stamp = reading
                if not (math.isfinite(value) and math.isfinite(stamp)):
                    return SafetyAction.ZERO_NON_FINITE
                future = future or stamp > latest_allowed
                implausible = implausible or not low <= value <= high
        if future:
            return SafetyAction.ZERO_BAD_STAMP
        return SafetyAction.ZERO_IMPLAUSIBLE if implausible else None

    def _stale(self, now_s: float, readings: tuple[Reading | None, ...]) -> bool:
        """Rule 4: a sensor that must be fresh has no reading, or one too old."""
        oldest_allowed = now_s - self.limits.stale_after_s
        for index in self._needed:
            reading = readings[index]
            if reading is None or reading.stamp_s < oldest_allowed:
                return True
        return False

    def _over_temperature(self, temperature: Reading | None) -> bool:
        """Rule 5, latched: above the cutoff until back below the release level."""
        if temperature is not None:
            if temperature.value > self.limits.cutoff_c:
                self.over_temperature = True
            elif temperature.value < self.limits.release_c:
                self.over_temperature = False
        return self.over_temperature

    def command(self, status: SolverStatus, plan: Matrix) -> tuple[float, SafetyAction]:
        """Rules 6-7 and the clamp: the voltage to publish for a solver's answer."""
        if status is SolverStatus.SOLVED and all_finite(plan):
            self._plan, self._failures = plan.copy(), 0
            voltage, action = float(plan[0]), SafetyAction.NONE
        else:
            self.counters.solver_failures += 1
            self.counters.invalid_solutions += status is SolverStatus.INVALID_SOLUTION
            if self._plan is None or self._failures >= min(self.limits.max_shifted_ticks, len(self._plan) - 1):
                return 0.0, self.zero(SafetyAction.ZERO_SOLVER_FAILURE)
            self._failures += 1
            voltage, action = float(self._plan[self._failures]), SafetyAction.SHIFTED_PLAN
        clamped = self.clamp(voltage)
        if not math.isfinite(clamped):
            return 0.0, self.zero(SafetyAction.ZERO_NON_FINITE)
        if abs(clamped - voltage) > CLAMP_REPORT_TOLERANCE_V and action is SafetyAction.NONE:
            action = SafetyAction.CLAMPED
        return clamped, action

    def clamp(self, voltage: float) -> float:
        """`voltage` within the limits; NaN stays NaN (for `command` to replace)."""
        return min(max(voltage, self.limits.voltage_min_v), self.limits.voltage_max_v)

    def zero(self, action: SafetyAction) -> SafetyAction:
        """Record a tick forced to 0 V by `action`; the plan made for a voltage we are not applying
        is no fallback any more."""
        self._plan, self._failures = None, 0
        self.counters.count(action)
        return action

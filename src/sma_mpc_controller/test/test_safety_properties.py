"""Property tests: whatever the sensors and the solver do, the published voltage is safe, and the
controller cannot stay corrupted.

Generated tick sequences with NaN, +-Inf, finite extremes (+-1e308, subnormals), values just outside
each plausible range, stale, missing, future-stamped and non-finite-stamped readings, and solver
failures (including answers flagged solved that break the QP's own limits): the voltage is always
finite and within the limits, and 0 V in every case the safety layer names. After any such
sequence, once the readings are plausible again, the commands converge to those of a fresh
controller fed the same readings.
"""

import math
from dataclasses import dataclass

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from sma_beam_model.catalog import load_scenario
from sma_mpc_controller.config import MpcConfig
from sma_mpc_controller.controller import MpcController
from sma_mpc_controller.estimator import EstimatorSettings
from sma_mpc_controller.measurements import Measurements, Reading
from sma_mpc_controller.qp import MpcQp
from sma_mpc_controller.safety import SafetyAction
from sma_mpc_controller.solver import SolveResult
from sma_mpc_controller.solver_daqp import DaqpSolver
from sma_mpc_controller.status import SolverStatus

LOADED = load_scenario("paper-simulation")
TS = LOADED.scenario.sample_time_s
# The thermal filter tuned to forget within a few ticks (its default keeps about 20 ticks of
# memory, 0.95 per tick, by design): the recovery property is about corrupted state, and a filter
# that averages readings would take RECOVERY_TICKS far beyond the deformation filter's to agree
# with a fresh one to 1e-6 V after a 30 K jump.
CONFIG = MpcConfig(LOADED.scenario, LOADED.models,
                   estimator=EstimatorSettings(temperature_process_noise_k=1.0, power_process_noise_w=1.0))
LIMITS = CONFIG.safety_limits()
RANGES = LIMITS.plausible
FUTURE_TICKS = LIMITS.future_tolerance_s / TS

SOLVER_MODES = ["ok", "ok", "ok", "infeasible", "max_iterations", "numerical", "nan_solved", "huge_solved",
                "out_of_bounds_solved", "poisoned"]


class FlakySolver:
    """The real DAQP back end, with failures injected on demand (`harness.mode`)."""

    name = "flaky"

    def __init__(self, qp: MpcQp, harness: "Harness") -> None:
        self._inner = DaqpSolver(qp)
        self._qp = qp
        self._harness = harness

    @property
    def mode(self) -> str:
        return self._harness.mode

    def solve(self) -> SolveResult:
        if self.mode == "poisoned":  # DAQP fed an absurd problem, as one -1e308 reading once did
            kept = self._qp.row_upper.copy()
            self._qp.row_upper[:] = -1e300
            result = self._inner.solve()
            self._qp.row_upper[:] = kept
            return result
        result = self._inner.solve()
        failures = {"infeasible": SolverStatus.INFEASIBLE, "max_iterations": SolverStatus.MAX_ITERATIONS,
                    "numerical": SolverStatus.NUMERICAL_ERROR}
        if self.mode in failures:
            return SolveResult(result.z, failures[self.mode], result.iterations, result.objective)
        if self.mode == "nan_solved":
            return SolveResult(np.full_like(result.z, np.nan), SolverStatus.SOLVED, 1, math.nan)
        if self.mode == "huge_solved":
            return SolveResult(result.z * 1e9 + 1e6, SolverStatus.SOLVED, 1, result.objective)
        if self.mode == "out_of_bounds_solved":  # what DAQP answered after one absurd temperature
            z = result.z.copy()
            z[0] = 20.2
            return SolveResult(z, SolverStatus.SOLVED, 1, result.objective)
        return result


class Harness:
    """One controller for all examples (reset between them, as activation does), with the solver
    failure to inject."""

    def __init__(self) -> None:
        self.mode = "ok"
        self.controller = MpcController(CONFIG, solver_factory=lambda qp: FlakySolver(qp, self))

    def fresh(self) -> MpcController:
        self.mode = "ok"
        self.controller.reset()
        return self.controller


def just_outside(r) -> list[float]:
    return [r.low - 1e-9 * max(1.0, abs(r.low)) - 1e-12, r.high + 1e-9 * max(1.0, abs(r.high)) + 1e-12]


EXTREMES = [math.nan, math.inf, -math.inf, 1e308, -1e308, 5e-324, -5e-324, 2.2250738585072014e-308]
values = {
    "deflection": st.one_of(st.floats(-0.02, 0.02), st.sampled_from(EXTREMES + just_outside(RANGES.deflection))),
    "temperature": st.one_of(st.floats(20.0, 70.0), st.sampled_from(EXTREMES + just_outside(RANGES.temperature)
                                                                    + [-40.0, -300.0])),
    "power": st.one_of(st.floats(-0.5, 1.5), st.sampled_from(EXTREMES + just_outside(RANGES.power) + [-50.0])),
}
# Age of a reading in ticks: fresh, late, stale, never received (None), in the future (negative,
# within and beyond the tolerance, and years ahead), or a non-finite stamp.
ages = st.one_of(st.just(0), st.just(0), st.integers(1, 3), st.integers(6, 50), st.none(),
                 st.sampled_from([-1, -FUTURE_TICKS, -FUTURE_TICKS - 1, -1e9 / TS, math.nan, math.inf]))


@dataclass
class Tick:
    readings: dict
    mode: str


ticks = st.builds(Tick, st.fixed_dictionaries({name: st.tuples(strategy, ages) for name, strategy in values.items()}),
                  st.sampled_from(SOLVER_MODES))


def reading(value: float, age, now: float) -> Reading | None:
    if age is None:
        return None
    return Reading(value, now - age * TS if math.isfinite(age) else age)


def check_safe(result, readings: dict, now: float, shifted_in_a_row: int, mode: str) -> int:
    """The safety properties of one tick; returns the shifted-plan run length."""
    voltage = result.voltage
    assert math.isfinite(voltage)
    assert LIMITS.voltage_min_v <= voltage <= LIMITS.voltage_max_v
    present = [r for r in readings.values() if r is not None]
    non_finite = any(not (math.isfinite(r.value) and math.isfinite(r.stamp_s)) for r in present)
    future = any(r.stamp_s > now + LIMITS.future_tolerance_s for r in present)
    implausible = any(r is not None and r.value not in getattr(RANGES, name) for name, r in readings.items())
    stale = any(r is None or r.stamp_s < now - LIMITS.stale_after_s for r in readings.values())
    expected = (SafetyAction.ZERO_NON_FINITE if non_finite else SafetyAction.ZERO_BAD_STAMP if future
                else SafetyAction.ZERO_IMPLAUSIBLE if implausible else SafetyAction.ZERO_STALE_DATA if stale
                else SafetyAction.ZERO_OVER_TEMPERATURE if readings["temperature"].value > LIMITS.cutoff_c
                else None)
    if expected is not None:
        assert (voltage, result.safety_action) == (0.0, expected)

    if result.safety_action is SafetyAction.SHIFTED_PLAN:
        shifted_in_a_row += 1
        assert result.status is not SolverStatus.SOLVED
        assert shifted_in_a_row <= LIMITS.max_shifted_ticks
    else:
        shifted_in_a_row = 0
    if result.safety_action is SafetyAction.ZERO_SOLVER_FAILURE:
        assert voltage == 0.0 and result.status is not SolverStatus.SOLVED
    if result.status is not SolverStatus.SOLVED:
        assert result.safety_action is not SafetyAction.NONE  # a failed solve is never applied as is
    if mode in ("huge_solved", "out_of_bounds_solved") and result.status is not SolverStatus.NOT_SOLVED:
        # An answer outside the QP's own bounds is a failure, never "clamped" and applied.
        assert result.status is SolverStatus.INVALID_SOLUTION
        assert result.safety_action in (SafetyAction.SHIFTED_PLAN, SafetyAction.ZERO_SOLVER_FAILURE)
    return shifted_in_a_row


def run_attack(harness: Harness, sequence: list[Tick]) -> tuple[MpcController, float]:
    controller = harness.fresh()
    shifted_in_a_row = 0
    now = 100.0
    for k, tick in enumerate(sequence):
        now = 100.0 + k * TS
        harness.mode = tick.mode
        readings = {name: reading(value, age, now) for name, (value, age) in tick.readings.items()}
        result = controller.step(now, Measurements(**readings))
        shifted_in_a_row = check_safe(result, readings, now, shifted_in_a_row, tick.mode)
    return controller, now


SAFETY = Harness()


@settings(max_examples=10_000, deadline=None)
@given(st.lists(ticks, min_size=1, max_size=25))
def test_published_voltage_is_always_safe(sequence):
    run_attack(SAFETY, sequence)


# A plausible stretch after the attack: a decaying 8 Hz vibration, a wire in its band.
RECOVERY_TICKS = 60  # the deformation filter forgets a wrong estimate by 0.68 per tick
STRETCH = [(5e-3 * math.exp(-0.1 * k * TS) * math.cos(2 * math.pi * 8.2 * k * TS), 50.5 + 0.01 * k, 0.4)
           for k in range(RECOVERY_TICKS)]
ATTACKED, REFERENCE = Harness(), Harness()


@settings(max_examples=1_000, deadline=None)
@given(st.lists(ticks, min_size=1, max_size=25))
def test_after_any_attack_plausible_readings_bring_back_the_fresh_controllers_commands(sequence):
    attacked, end = run_attack(ATTACKED, sequence)
    ATTACKED.mode = "ok"
    reference = REFERENCE.fresh()
    for k, (deflection, temperature, power) in enumerate(STRETCH):
        now = end + (k + 1) * TS
        measurements = Measurements.at(now, deflection, temperature, power)
        got, expected = attacked.step(now, measurements), reference.step(now, measurements)
    assert got.status is SolverStatus.SOLVED and expected.status is SolverStatus.SOLVED
    assert abs(got.voltage - expected.voltage) <= 1e-6

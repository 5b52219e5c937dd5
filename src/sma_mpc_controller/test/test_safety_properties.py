"""Property tests: whatever the sensors and the solver do, the published voltage is safe.

Thousands of generated tick sequences with NaN, +-Inf, huge values, stale or missing readings and
solver failures: the voltage is always finite and within the limits, and 0 V in every case the
safety layer names (non-finite or stale data, over-temperature, failures beyond the shifted plan).
"""

import math
from dataclasses import dataclass

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from sma_beam_model.catalog import load_scenario
from sma_mpc_controller.config import MpcConfig
from sma_mpc_controller.controller import MpcController
from sma_mpc_controller.qp import MpcQp
from sma_mpc_controller.safety import Reading, SafetyAction
from sma_mpc_controller.solver import SolveResult
from sma_mpc_controller.solver_daqp import DaqpSolver
from sma_mpc_controller.status import SolverStatus

LOADED = load_scenario("paper-simulation")
TS = LOADED.scenario.sample_time_s
CONFIG = MpcConfig(LOADED.scenario, LOADED.models)
LIMITS = CONFIG.safety_limits()

SOLVER_MODES = ["ok", "ok", "ok", "infeasible", "max_iterations", "numerical", "nan_solved", "huge_solved"]


class FlakySolver:
    """The real DAQP back end, with failures injected on demand."""

    name = "flaky"

    def __init__(self, qp: MpcQp) -> None:
        self._inner = DaqpSolver(qp)
        self.mode = "ok"

    def solve(self) -> SolveResult:
        result = self._inner.solve()
        failures = {"infeasible": SolverStatus.INFEASIBLE, "max_iterations": SolverStatus.MAX_ITERATIONS,
                    "numerical": SolverStatus.NUMERICAL_ERROR}
        if self.mode in failures:
            return SolveResult(result.z, failures[self.mode], result.iterations, result.objective)
        if self.mode == "nan_solved":
            return SolveResult(np.full_like(result.z, np.nan), SolverStatus.SOLVED, 1, math.nan)
        if self.mode == "huge_solved":
            return SolveResult(result.z * 1e9 + 1e6, SolverStatus.SOLVED, 1, result.objective)
        return result


values = {
    "deflection": st.one_of(st.floats(-0.02, 0.02), st.sampled_from([math.nan, math.inf, -math.inf, 1e300, -1e300])),
    "temperature": st.one_of(st.floats(20.0, 70.0), st.sampled_from([math.nan, math.inf, -math.inf, 1e300])),
    "power": st.one_of(st.floats(-0.5, 1.5), st.sampled_from([math.nan, math.inf, -math.inf, -1e300])),
}
# Age of a reading in ticks: fresh, late, stale, never received (None), or a non-finite stamp.
ages = st.one_of(st.just(0), st.just(0), st.integers(1, 3), st.integers(6, 50), st.none(), st.just(math.nan))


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


@settings(max_examples=1500, deadline=None)
@given(st.lists(ticks, min_size=1, max_size=25))
def test_published_voltage_is_always_safe(sequence):
    solvers = []

    def factory(qp):
        solvers.append(FlakySolver(qp))
        return solvers[-1]

    controller = MpcController(CONFIG, solver_factory=factory)
    shifted_in_a_row = 0
    for k, tick in enumerate(sequence):
        now = 100.0 + k * TS
        solvers[-1].mode = tick.mode
        readings = {name: reading(value, age, now) for name, (value, age) in tick.readings.items()}
        result = controller.step(now, readings["deflection"], readings["temperature"], readings["power"])
        voltage = result.voltage

        assert math.isfinite(voltage)
        assert LIMITS.voltage_min_v <= voltage <= LIMITS.voltage_max_v

        present = [r for r in readings.values() if r is not None]
        non_finite = any(not (math.isfinite(r.value) and math.isfinite(r.stamp_s)) for r in present)
        stale = any(r is None or r.stamp_s < now - LIMITS.stale_after_s for r in readings.values())
        if non_finite:
            assert (voltage, result.safety_action) == (0.0, SafetyAction.ZERO_NON_FINITE)
        elif stale:
            assert (voltage, result.safety_action) == (0.0, SafetyAction.ZERO_STALE_DATA)
        elif readings["temperature"].value > LIMITS.cutoff_c:
            assert (voltage, result.safety_action) == (0.0, SafetyAction.ZERO_OVER_TEMPERATURE)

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
        if tick.mode == "huge_solved" and result.status is SolverStatus.SOLVED:
            assert abs(voltage) == LIMITS.voltage_max_v  # clamped, never beyond

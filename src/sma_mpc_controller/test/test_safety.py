"""The safety layer's rules, one by one."""

import math

import numpy as np
import pytest

from sma_mpc_controller.safety import Reading, SafetyAction, SafetyLayer, SafetyLimits
from sma_mpc_controller.status import SolverStatus

LIMITS = SafetyLimits(voltage_min_v=-8.0, voltage_max_v=8.0, stale_after_s=0.05, max_shifted_ticks=3,
                      cutoff_c=60.0, release_c=55.0, thermal_measurements_required=True)
PLAN = np.array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0])


def fresh(now=1.0, deflection=1e-3, temperature=52.0, power=0.5):
    return now, Reading(deflection, now), Reading(temperature, now), Reading(power, now)


def test_good_inputs_pass_and_the_plan_is_applied():
    layer = SafetyLayer(LIMITS)
    assert layer.check_inputs(*fresh()) is None
    assert layer.command(SolverStatus.SOLVED, PLAN) == (1.0, SafetyAction.NONE)


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
@pytest.mark.parametrize("which", ["deflection", "temperature", "power"])
def test_a_non_finite_measurement_gives_zero(which, bad):
    now, *readings = fresh(**{which: bad})
    assert SafetyLayer(LIMITS).check_inputs(now, *readings) is SafetyAction.ZERO_NON_FINITE


@pytest.mark.parametrize("which", [1, 2, 3])
def test_stale_or_missing_data_gives_zero(which):
    now, *readings = fresh()
    old = list(readings)
    old[which - 1] = Reading(readings[which - 1].value, now - 0.06)
    assert SafetyLayer(LIMITS).check_inputs(now, *old) is SafetyAction.ZERO_STALE_DATA
    old[which - 1] = None
    assert SafetyLayer(LIMITS).check_inputs(now, *old) is SafetyAction.ZERO_STALE_DATA


def test_thermal_data_is_not_needed_without_thermal_limits():
    layer = SafetyLayer(SafetyLimits(-7.0, 7.0, 0.005, 3, 80.0, 75.0, thermal_measurements_required=False))
    assert layer.check_inputs(1.0, Reading(1e-3, 1.0), None, None) is None


def test_over_temperature_latches_until_below_the_release():
    layer = SafetyLayer(LIMITS)
    assert layer.check_inputs(*fresh(temperature=60.5)) is SafetyAction.ZERO_OVER_TEMPERATURE
    assert layer.check_inputs(*fresh(temperature=57.0)) is SafetyAction.ZERO_OVER_TEMPERATURE
    assert layer.check_inputs(*fresh(temperature=55.0)) is SafetyAction.ZERO_OVER_TEMPERATURE
    assert layer.check_inputs(*fresh(temperature=54.9)) is None
    assert layer.check_inputs(*fresh(temperature=57.0)) is None  # below the cutoff, not latched


@pytest.mark.parametrize("status", [SolverStatus.INFEASIBLE, SolverStatus.MAX_ITERATIONS,
                                    SolverStatus.NUMERICAL_ERROR])
def test_solver_failure_shifts_the_previous_plan_then_gives_zero(status):
    layer = SafetyLayer(LIMITS)
    layer.command(SolverStatus.SOLVED, PLAN)
    got = [layer.command(status, np.full(6, np.nan)) for _ in range(5)]
    assert got[:3] == [(2.0, SafetyAction.SHIFTED_PLAN), (3.0, SafetyAction.SHIFTED_PLAN),
                       (4.0, SafetyAction.SHIFTED_PLAN)]
    assert got[3:] == [(0.0, SafetyAction.ZERO_SOLVER_FAILURE)] * 2


def test_a_non_finite_plan_flagged_solved_is_a_failure():
    layer = SafetyLayer(LIMITS)
    assert layer.command(SolverStatus.SOLVED, np.array([math.nan, 1.0])) == (0.0, SafetyAction.ZERO_SOLVER_FAILURE)


def test_failure_without_a_previous_plan_gives_zero_never_the_last_output():
    layer = SafetyLayer(LIMITS)
    assert layer.command(SolverStatus.INFEASIBLE, PLAN) == (0.0, SafetyAction.ZERO_SOLVER_FAILURE)


def test_a_zeroing_tick_discards_the_plan():
    layer = SafetyLayer(LIMITS)
    layer.command(SolverStatus.SOLVED, PLAN)
    now, _, temperature, power = fresh()
    layer.check_inputs(now, Reading(math.nan, now), temperature, power)
    assert layer.command(SolverStatus.INFEASIBLE, PLAN) == (0.0, SafetyAction.ZERO_SOLVER_FAILURE)


@pytest.mark.parametrize(("planned", "expected"), [(12.0, 8.0), (-30.0, -8.0), (8.0 + 1e-9, 8.0)])
def test_commands_are_clamped_to_the_voltage_limits(planned, expected):
    voltage, action = SafetyLayer(LIMITS).command(SolverStatus.SOLVED, np.array([planned, 0.0]))
    assert voltage == expected
    assert action is (SafetyAction.CLAMPED if abs(planned - expected) > 1e-6 else SafetyAction.NONE)


"""The safety layer's rules, one by one."""

import math
from dataclasses import replace

import numpy as np
import pytest

from sma_mpc_controller.measurements import Measurements, Reading
from sma_mpc_controller.plausibility import Plausibility, PlausibleRange
from sma_mpc_controller.safety import SafetyAction, SafetyLayer, SafetyLimits
from sma_mpc_controller.status import SolverStatus

PLAUSIBLE = Plausibility(deflection=PlausibleRange(-0.05, 0.05), temperature=PlausibleRange(2.0, 110.0),
                         power=PlausibleRange(-3.0, 117.0))
LIMITS = SafetyLimits(voltage_min_v=-8.0, voltage_max_v=8.0, stale_after_s=0.05, future_tolerance_s=0.02,
                      max_shifted_ticks=3, cutoff_c=60.0, release_c=55.0, thermal_measurements_required=True,
                      plausible=PLAUSIBLE)
PLAN = np.array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0])


def fresh(now=1.0, deflection=1e-3, temperature=52.0, power=0.5):
    return now, Measurements.at(now, deflection, temperature, power)


def test_good_inputs_pass_and_the_plan_is_applied():
    layer = SafetyLayer(LIMITS)
    assert layer.check_inputs(*fresh()) is None
    assert layer.command(SolverStatus.SOLVED, PLAN) == (1.0, SafetyAction.NONE)


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
@pytest.mark.parametrize("which", ["deflection", "temperature", "power"])
def test_a_non_finite_measurement_gives_zero(which, bad):
    layer = SafetyLayer(LIMITS)
    assert layer.check_inputs(*fresh(**{which: bad})) is SafetyAction.ZERO_NON_FINITE
    assert layer.counters.rejected_non_finite == 1


@pytest.mark.parametrize(("which", "value"), [
    ("deflection", 0.0501), ("deflection", -1e308), ("temperature", -40.0), ("temperature", -300.0),
    ("temperature", 1.9), ("temperature", 110.1), ("temperature", -1e308), ("temperature", 5e-324),
    ("power", -50.0), ("power", -3.01), ("power", 1e308), ("power", -1e308)])
def test_an_implausible_measurement_gives_zero_and_is_counted(which, value):
    layer = SafetyLayer(LIMITS)
    assert layer.check_inputs(*fresh(**{which: value})) is SafetyAction.ZERO_IMPLAUSIBLE
    assert layer.counters.rejected_implausible == 1 and not layer.over_temperature


@pytest.mark.parametrize("which", ["deflection", "temperature", "power"])
def test_a_reading_stamped_in_the_future_gives_zero(which):
    now, readings = fresh()
    ahead = getattr(readings, which)._replace(stamp_s=now + 0.0201)
    layer = SafetyLayer(LIMITS)
    assert layer.check_inputs(now, replace(readings, **{which: ahead})) is SafetyAction.ZERO_BAD_STAMP
    within = ahead._replace(stamp_s=now + 0.02)
    assert layer.check_inputs(now, replace(readings, **{which: within})) is None
    assert layer.counters.rejected_bad_stamp == 1


@pytest.mark.parametrize("which", ["deflection", "temperature", "power"])
def test_stale_or_missing_data_gives_zero(which):
    now, readings = fresh()
    old = replace(readings, **{which: Reading(getattr(readings, which).value, now - 0.06)})
    assert SafetyLayer(LIMITS).check_inputs(now, old) is SafetyAction.ZERO_STALE_DATA
    missing = replace(readings, **{which: None})
    assert SafetyLayer(LIMITS).check_inputs(now, missing) is SafetyAction.ZERO_STALE_DATA


def test_thermal_data_is_not_needed_without_thermal_limits():
    layer = SafetyLayer(replace(LIMITS, thermal_measurements_required=False))
    assert layer.check_inputs(1.0, Measurements(deflection=Reading(1e-3, 1.0))) is None


def test_several_sources_give_zero_before_any_other_rule_and_the_readings_are_rejected():
    layer = SafetyLayer(LIMITS)
    layer.several_sources = True
    for measurements in (fresh(), fresh(temperature=math.nan), fresh(temperature=500.0)):
        assert layer.check_inputs(*measurements) is SafetyAction.ZERO_SEVERAL_SOURCES
    assert layer.counters.several_sources == 3 and layer.counters.rejected_non_finite == 0
    assert SafetyAction.ZERO_SEVERAL_SOURCES.rejects_readings  # a rogue's readings never reach the estimator
    layer.reset()  # an activation does not forget the graph: a second publisher is still there
    assert layer.check_inputs(*fresh()) is SafetyAction.ZERO_SEVERAL_SOURCES
    layer.several_sources = False
    assert layer.check_inputs(*fresh()) is None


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
    now, readings = fresh()
    layer.check_inputs(now, replace(readings, deflection=Reading(math.nan, now)))
    assert layer.command(SolverStatus.INFEASIBLE, PLAN) == (0.0, SafetyAction.ZERO_SOLVER_FAILURE)


@pytest.mark.parametrize(("planned", "expected"), [(12.0, 8.0), (-30.0, -8.0), (8.0 + 1e-9, 8.0)])
def test_commands_are_clamped_to_the_voltage_limits(planned, expected):
    voltage, action = SafetyLayer(LIMITS).command(SolverStatus.SOLVED, np.array([planned, 0.0]))
    assert voltage == expected
    assert action is (SafetyAction.CLAMPED if abs(planned - expected) > 1e-6 else SafetyAction.NONE)


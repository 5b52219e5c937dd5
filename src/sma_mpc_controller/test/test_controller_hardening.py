"""The controller core against finite, well-formed inputs that used to turn it against the wire
(one test per finding of the hardening issue that needs no graph)."""

import math
from dataclasses import replace

import numpy as np
import pytest

from sma_beam_model.catalog import load_scenario
from sma_beam_model.errors import ConfigError
from sma_beam_model.plant import LinearPlant
from sma_mpc_controller.config import HardCeilings, MpcConfig, SafetySettings
from sma_mpc_controller.controller import DesignError, MpcController
from sma_mpc_controller.measurements import Measurements, Reading
from sma_mpc_controller.parameters import config_from_parameters, parameter_specs
from sma_mpc_controller.safety import SafetyAction
from sma_mpc_controller.solver_daqp import DaqpSolver
from sma_mpc_controller.status import SolverStatus

LOADED = load_scenario("paper-simulation")
TS = LOADED.scenario.sample_time_s
CONFIG = MpcConfig(LOADED.scenario, LOADED.models)


def plant_readings(ticks: int):
    """The eq. 29 plant under 0 V: measurements of a vibrating beam, tick by tick."""
    plant = LinearPlant(LOADED.scenario, LOADED.models)
    for k in range(ticks):
        out = plant.measure()
        yield k * TS, Measurements.at(k * TS, out.deflection_m, out.temperature_c, out.power_w)
        plant.advance(0.0, TS)


def commands(controller, inputs):
    return [controller.step(now, m) for now, m in inputs]


def with_reading(inputs, tick, sensor, value=None, stamp_s=None):
    """`inputs` with one reading changed at `tick`."""
    changed = list(inputs)
    now, m = changed[tick]
    old = getattr(m, sensor)
    new = Reading(old.value if value is None else value, old.stamp_s if stamp_s is None else stamp_s)
    changed[tick] = (now, replace(m, **{sensor: new}))
    return changed


@pytest.mark.parametrize(("sensor", "value"), [("temperature", -1e308), ("temperature", -1e200),
                                               ("temperature", -1e100), ("power", 1e308), ("power", -1e308)])
def test_one_absurd_finite_reading_gives_one_zero_tick_then_the_same_commands_as_a_nan(sensor, value):
    """Finding 1: it used to make DAQP plan 20.2 V and latch +8 V for good."""
    inputs = list(plant_readings(200))
    absurd = commands(MpcController(CONFIG), with_reading(inputs, 50, sensor, value))
    assert (absurd[50].voltage, absurd[50].safety_action) == (0.0, SafetyAction.ZERO_IMPLAUSIBLE)
    # The reading never reached the estimator or the QP: from then on the controller acts exactly
    # as one whose reading at that tick was merely lost to NaN.
    lost = commands(MpcController(CONFIG), with_reading(inputs, 50, sensor, math.nan))
    assert [r.voltage for r in absurd[51:]] == [r.voltage for r in lost[51:]]
    assert all(r.status is SolverStatus.SOLVED for r in absurd[51:])
    # Nothing latched: soon the commands are those of a controller that never saw the reading.
    clean = commands(MpcController(CONFIG), inputs)
    assert max(abs(a.voltage - c.voltage) for a, c in zip(absurd[150:], clean[150:], strict=True)) < 1e-6


def test_daqp_after_an_absurd_problem_answers_outside_its_bounds_and_the_controller_refuses_it():
    """Finding 1's mechanism: the warm start survives the absurd problem, the next answer is
    flagged solved at tens of volts. The check of the answer turns it into a failure."""
    controller = MpcController(CONFIG)
    qp, daqp = controller.qp, DaqpSolver(controller.qp)
    normal = (np.array([5e-3, 0.0]), np.array([0.0, 28.0]))
    qp.update(*normal)
    assert qp.satisfied_by(daqp.solve().z, 1e-9)
    qp.update(np.array([5e-3, 0.0]), np.array([0.0, -1e300]))
    daqp.solve()
    qp.update(*normal)
    after = daqp.solve()
    assert after.status is SolverStatus.SOLVED and not qp.satisfied_by(after.z, 1.0)  # DAQP's own answer
    assert np.abs(after.z[:qp.horizon]).max() > 8.0


def test_a_solver_failure_renews_the_solver_and_activation_starts_clean():
    made = []

    def factory(qp):
        made.append(DaqpSolver(qp))
        return made[-1]

    controller = MpcController(CONFIG, solver_factory=factory)
    inputs = list(plant_readings(10))
    commands(controller, inputs[:3])
    assert len(made) == 1  # no renewal while all is well
    controller.step(*with_reading(inputs, 3, "deflection", math.nan)[3])
    controller.step(*inputs[4])
    assert len(made) == 2  # a new solver, without the old warm start
    controller.reset()
    controller.step(*inputs[5])
    assert len(made) == 3


@pytest.mark.parametrize(("sensor", "value"), [("temperature", -40.0), ("temperature", -300.0), ("power", -50.0)])
def test_implausible_readings_give_zero_and_never_heat(sensor, value):
    """Finding 2: -40 degC, -300 degC and -50 W were used, and the controller heated."""
    inputs = list(plant_readings(50))
    for k in range(10, 50):
        inputs = with_reading(inputs, k, sensor, value)
    results = commands(MpcController(CONFIG), inputs)
    assert all((r.voltage, r.safety_action) == (0.0, SafetyAction.ZERO_IMPLAUSIBLE) for r in results[10:])


def test_one_absurd_deflection_does_not_give_zero_for_ever():
    """Finding 2: a deflection of 1e308 used to give 3 shifted ticks, then 0 V until reactivation."""
    results = commands(MpcController(CONFIG), with_reading(list(plant_readings(100)), 20, "deflection", 1e308))
    assert results[20].safety_action is SafetyAction.ZERO_IMPLAUSIBLE
    assert all(r.status is SolverStatus.SOLVED for r in results[21:])
    assert any(r.voltage != 0.0 for r in results[21:])


def test_one_future_stamp_does_not_blind_the_estimator():
    """Finding 3: one sample stamped in 2036 made every later sample "not fresh"."""
    inputs = list(plant_readings(200))
    year_2036 = 2.1e9
    future = MpcController(CONFIG)
    results = commands(future, with_reading(inputs, 50, "deflection", stamp_s=year_2036))
    assert (results[50].voltage, results[50].safety_action) == (0.0, SafetyAction.ZERO_BAD_STAMP)
    lost = commands(MpcController(CONFIG), with_reading(inputs, 50, "deflection", math.nan))
    assert [r.voltage for r in results[51:]] == [r.voltage for r in lost[51:]]
    measured = inputs[-1][1].deflection.value
    assert future.estimates[0][0] == pytest.approx(measured, abs=2e-5)  # still following the beam
    assert future.safety.counters.rejected_bad_stamp == 1


def values_with(**changes):
    specs = parameter_specs(LOADED, "paper-simulation", "")
    values = {spec.name: spec.default for spec in specs}
    values.update(changes)
    return values


CEILINGS = config_from_parameters(values_with()).ceilings


@pytest.mark.parametrize(("changes", "parameter"), [
    ({"voltage_max_v": 100.0}, "voltage_max_v"), ({"voltage_min_v": -100.0}, "voltage_min_v"),
    ({"over_temperature_cutoff_c": math.inf}, "over_temperature_cutoff_c"),
    ({"over_temperature_cutoff_c": 61.0}, "over_temperature_cutoff_c"),
    ({"stale_after_ticks": 1000}, "stale_after_ticks")])
def test_no_live_change_can_exceed_the_hard_ceilings(changes, parameter):
    """Finding 5: +-100 V, a cutoff of +Inf and a stale limit of 1000 ticks were accepted."""
    with pytest.raises(ConfigError) as error:
        config_from_parameters(values_with(**changes), CEILINGS)
    assert error.value.field == parameter


def test_removing_the_upper_temperature_limit_keeps_the_hard_cutoff():
    """Finding 5: an upper limit of NaN moved the cutoff to 80 degC."""
    config = config_from_parameters(values_with(temperature_max_c=math.nan), CEILINGS)
    assert config.safety_limits().cutoff_c == CEILINGS.cutoff_c == 60.0


def test_tighter_live_limits_are_accepted_and_ceilings_come_from_the_start_or_a_parameter():
    config = config_from_parameters(values_with(voltage_max_v=5.0, over_temperature_cutoff_c=58.0), CEILINGS)
    assert config.safety_limits().voltage_max_v == 5.0 and config.safety_limits().cutoff_c == 58.0
    assert HardCeilings(voltage_v=8.0, cutoff_c=60.0, max_data_age_s=5 * TS) == CEILINGS
    given = config_from_parameters(values_with(hard_voltage_limit_v=6.0, voltage_max_v=6.0, voltage_min_v=-6.0))
    assert given.ceilings.voltage_v == 6.0
    with pytest.raises(ConfigError, match=r"beyond the hard limit 6\.0 V"):
        config_from_parameters(values_with(hard_voltage_limit_v=6.0))  # the scenario's 8 V is beyond it


def test_a_reconfiguration_that_fails_to_build_changes_nothing():
    """Finding 7: the new controller is built whole before anything is swapped."""
    controller = MpcController(CONFIG)
    inputs = list(plant_readings(20))
    commands(controller, inputs[:10])
    before = (controller.qp, controller.solver, controller.config)

    def broken_solver(qp):
        raise RuntimeError("DAQP setup failed with exit flag -6")

    controller._injected_factory = broken_solver
    with pytest.raises(DesignError, match=r"controller: cannot be designed .*exit flag -6"):
        controller.reconfigured(replace(CONFIG, safety=SafetySettings(stale_after_ticks=4)))
    assert (controller.qp, controller.solver, controller.config) == before
    assert controller.step(*inputs[10]).status is SolverStatus.SOLVED


def test_a_reconfigured_controller_carries_on_from_the_running_one():
    inputs = list(plant_readings(40))
    running, reference = MpcController(CONFIG), MpcController(CONFIG)
    commands(running, inputs[:20])
    commands(reference, inputs[:20])
    candidate = running.reconfigured(replace(CONFIG, solver="reference"))
    candidate.continue_from(running)
    a, b = commands(candidate, inputs[20:]), commands(reference, inputs[20:])
    assert max(abs(x.voltage - y.voltage) for x, y in zip(a, b, strict=True)) < 1e-6
    running.safety.several_sources = True  # a second sensor publisher outlives a parameter change
    candidate = running.reconfigured(replace(CONFIG, solver="reference"))
    candidate.continue_from(running)
    assert candidate.safety.several_sources


def test_every_declared_setting_is_a_parameter_that_reaches_the_configuration():
    """One declaration per setting: the node's parameters are generated from the dataclasses, and
    each value lands in the configuration it declares."""
    from sma_beam_model.scenario import ControllerSettings
    from sma_beam_model.settings import declared_settings
    from sma_mpc_controller.config import SafetySettings
    from sma_mpc_controller.estimator import EstimatorSettings
    from sma_mpc_controller.qp import QpSettings

    where = {ControllerSettings: lambda c: c.scenario.controller, SafetySettings: lambda c: c.safety,
             EstimatorSettings: lambda c: c.estimator, QpSettings: lambda c: c.qp}
    names = {spec.name for spec in parameter_specs(LOADED, "paper-simulation", "")}
    checked = 0
    for group, part in where.items():
        for declared in declared_settings(group):
            assert declared.name in names
            if declared.setting.low is None or declared.kind is bool:
                continue
            value = declared.kind(declared.setting.low)
            config = config_from_parameters(values_with(**{declared.name: value}))
            assert getattr(part(config), declared.field) == value, declared.name
            checked += 1
    assert checked >= 10

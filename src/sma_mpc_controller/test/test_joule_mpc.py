"""The MPC on the Joule model (thermal.kind joule): its limits on stored problems against the
exact nonlinear limits (scipy's SLSQP as the independent reference), its wire estimate, and the
closed loop on the physical plant."""

import json
import math
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
from open_loop import run_open_loop
from scipy.optimize import minimize

from sma_beam_model.catalog import load_scenario
from sma_beam_model.design import mpc_design
from sma_beam_model.errors import ConfigError
from sma_beam_model.joule import JouleWires
from sma_beam_model.plant import PhysicalPlant
from sma_mpc_controller.adaptation import AdaptationSettings
from sma_mpc_controller.closed_loop import run_closed_loop
from sma_mpc_controller.config import MpcConfig
from sma_mpc_controller.controller import MpcController
from sma_mpc_controller.estimator import EstimatorSettings, WireTemperatureEstimator
from sma_mpc_controller.joule_rows import JouleRows
from sma_mpc_controller.measurements import Measurements
from sma_mpc_controller.qp import MpcQp, QpSettings
from sma_mpc_controller.safety import SafetyAction
from sma_mpc_controller.solvers import SOLVERS
from sma_mpc_controller.status import SolverStatus

SCENARIO = "physical-simulation"
CHORD_MARGIN_K = 0.025
STORED = json.loads((Path(__file__).parent / "data" / "stored_joule_problems.json").read_text())[SCENARIO]


@pytest.fixture(scope="module")
def loaded():
    return load_scenario(SCENARIO)


@pytest.fixture(scope="module")
def design(loaded):
    return mpc_design(loaded.scenario, loaded.models)


def solve(design, problem, solver="daqp"):
    """One tick's QP of a stored problem: (plan, slacks, result)."""
    qp = MpcQp(design, QpSettings())
    rows = JouleRows(qp, design.joule)
    rows.remember(np.array(problem["last_plan_v"]))
    qp.update(np.array(problem["x_d"]), np.array(problem["wires_k"]))
    result, _ = rows.solve(SOLVERS[solver](qp), np.array(problem["wires_k"]))
    return result.z[: qp.horizon], qp.slacks(result.z), result


def exact_reference(design, problem, ours):
    """The same cost under the exact limits on both wires, hard: SLSQP's best plan from several
    starts (ours among them, so that it is at least as good where ours keeps the limits), or None
    when it finds none that keeps them."""
    cost, limits = design.cost, design.joule
    x_d, wires = np.array(problem["x_d"]), np.array(problem["wires_k"])
    scale = float(np.max(np.diag(cost.H)))

    def objective(u):
        return (u @ cost.H @ u + 2 * x_d @ cost.G.T @ u) / scale

    def jacobian(u):
        return 2 * (cost.H @ u + cost.G @ x_d) / scale

    def temperatures(u):
        return limits.predict_k(wires, u).ravel()

    constraints = [{"type": "ineq", "fun": lambda u: limits.upper_k - temperatures(u)},
                   {"type": "ineq", "fun": lambda u: temperatures(u) - limits.lower_k}]
    best = None
    for start in (np.zeros(limits.horizon), ours):
        found = minimize(objective, start, jac=jacobian, method="SLSQP", bounds=[(-8.0, 8.0)] * limits.horizon,
                         constraints=constraints, options={"maxiter": 500, "ftol": 1e-12})
        feasible = (np.all(temperatures(found.x) <= limits.upper_k + 1e-6)
                    and np.all(temperatures(found.x) >= limits.lower_k - 1e-6))
        # "success" is often False at a point it cannot improve in ftol ("positive directional
        # derivative"): its plan is judged by the limits themselves.
        if feasible and (best is None or objective(found.x) < objective(best)):
            best = found.x
    return best, objective


def test_the_voltage_applied_never_heats_a_wire_past_its_upper_limit(design):
    wires = design.joule.wires
    for problem in STORED:
        plan, _, result = solve(design, problem)
        assert result.status is SolverStatus.SOLVED
        now = np.array(problem["wires_k"])
        after = wires.step(now, float(plan[0]))
        assert np.all(after <= np.maximum(design.joule.upper_k, wires.decay * now) + 1e-9), problem


def test_the_limits_hold_wherever_the_exact_problem_is_feasible(design):
    feasible, gaps = 0, []
    for problem in STORED:
        plan, slacks, _ = solve(design, problem)
        exact, objective = exact_reference(design, problem, plan)
        if exact is None:
            continue
        feasible += 1
        predicted = design.joule.predict_k(np.array(problem["wires_k"]), plan)
        # Chords and tangents are conservative: the wires keep the limits, with no slack unless the
        # exact problem is that close to infeasible (the chords' 0.023 K over a horizon at most).
        assert np.all(slacks <= CHORD_MARGIN_K), problem
        assert predicted.max() <= design.joule.upper_k + slacks[:2].max() + 1e-6
        assert predicted.min() >= design.joule.lower_k - slacks[2:].max() - 1e-6
        gaps.append((objective(plan) - objective(exact)) / max(abs(objective(exact)), 1.0))
    assert feasible >= 100  # the run's problems, and the edges that can be held
    # Nearly as good as the exact optimum: the chords between 1 V breakpoints cost a little, and a
    # wire below its lower limit more (the tangents' pessimism: 0.78 at the 49.7 degC edge, where the
    # objective is near zero).
    assert np.median(gaps) <= 0.02 and np.percentile(gaps, 95) <= 0.05


def test_a_wire_past_its_limit_makes_the_plan_pay_slack_and_not_heat_it(design):
    both_hot = next(p for p in STORED if p["tick"] is None and min(p["wires_k"]) > design.joule.upper_k)
    plan, slacks, result = solve(design, both_hot)
    assert result.status is SolverStatus.SOLVED and abs(plan[0]) <= 1e-9
    assert slacks.max() > 0


def test_daqp_and_the_reference_agree_on_the_stored_problems(design):
    worst = max(float(np.max(np.abs(solve(design, p)[0] - solve(design, p, "reference")[0]))) for p in STORED)
    assert worst <= 1e-4


def test_the_wire_estimate_follows_the_model_without_readings(loaded):
    wires = JouleWires.from_eq5(loaded.models.thermal, loaded.scenario.sample_time_s)
    estimator = WireTemperatureEstimator(wires, EstimatorSettings())
    assert estimator.update(0.0, None, None) is None
    np.testing.assert_array_equal(estimator.update(0.0, None, 30.0), [30.0, 30.0])
    # No reading: both wires by the model, each heated by its own half of u.
    np.testing.assert_allclose(estimator.update(4.0, None, None), wires.step(np.array([30.0, 30.0]), 4.0))


def test_the_heated_wire_becomes_the_uncertain_one(loaded):
    wires = JouleWires.from_eq5(loaded.models.thermal, loaded.scenario.sample_time_s)
    estimator = WireTemperatureEstimator(wires, EstimatorSettings())
    estimator.update(0.0, None, 30.0)
    for _ in range(100):
        estimator.update(-3.0, None, None)  # heats the negative wire only
    spread = np.sqrt(np.diag(estimator.covariance))
    assert spread[1] > 5 * spread[0]


def test_a_surprising_reading_moves_the_uncertain_wire_not_the_one_predicted_hotter_by_a_hair(loaded):
    wires = JouleWires.from_eq5(loaded.models.thermal, loaded.scenario.sample_time_s)
    estimator = WireTemperatureEstimator(wires, EstimatorSettings())
    estimator.update(0.0, None, 30.0)
    estimator.state = np.array([30.01, 30.0])  # the positive wire hotter by a hair, and sure of it
    estimator.covariance = np.diag([0.02**2, 1.0])
    predicted = wires.decay * estimator.state
    moved = estimator.update(0.0, None, float(predicted[0]) + 0.5) - predicted
    assert moved[1] > 0.4 and abs(moved[0]) < 0.05  # the surprise goes to the uncertain wire
    # A reading the belief expects moves neither much.
    predicted = wires.decay * estimator.state
    expected = estimator.update(0.0, None, float(predicted.max())) - predicted
    assert np.all(np.abs(expected) < 0.1)


def test_noisy_readings_of_the_hotter_wire_are_averaged_out(loaded):
    wires = JouleWires.from_eq5(loaded.models.thermal, loaded.scenario.sample_time_s)
    noise, rng = 0.05, np.random.default_rng(3)
    estimator = WireTemperatureEstimator(wires, EstimatorSettings(temperature_noise_c=noise))
    truth = np.array([30.0, 20.0])
    errors = []
    for k in range(2000):
        voltage = 1.5 * math.sin(0.05 * k) + 0.5
        if k:
            truth = wires.step(truth, voltage)
        estimate = estimator.update(voltage, None, float(truth.max()) + noise * rng.standard_normal())
        if k > 500:
            errors.append(estimate[0] - truth[0])
    assert np.sqrt(np.mean(np.square(errors))) < 0.3 * noise


def test_osqp_is_refused_with_the_joule_model_naming_the_setting(loaded):
    with pytest.raises(ConfigError, match=r"solver.*daqp"):
        MpcConfig(loaded.scenario, loaded.models, solver="osqp")


def test_the_closed_loop_holds_both_wires_in_the_band_on_the_physical_plant_without_the_latch(loaded):
    scenario = loaded.scenario
    controller = MpcController(MpcConfig(scenario, loaded.models))
    plant = PhysicalPlant(scenario, loaded.models)
    wires = []
    closed = run_closed_loop(controller, plant, scenario.ticks, lambda _: wires.append(plant.wire_temperatures_k))
    wires_c = np.array(wires) + scenario.ambient_temperature_c
    assert wires_c.min() >= 49.5 and wires_c.max() <= 55.5
    actions = Counter(tick.safety_action for tick in closed.ticks)
    assert actions[SafetyAction.ZERO_OVER_TEMPERATURE] == 0
    assert sum(tick.fallback_active for tick in closed.ticks) < 0.01 * scenario.ticks
    opened = run_open_loop(PhysicalPlant(scenario, loaded.models), scenario.ticks, scenario.sample_time_s)
    assert np.abs(closed.deflection_m).sum() <= 0.95 * np.abs(opened.deflection_m).sum()


def test_the_mpc_never_sees_the_plant_mismatch(loaded):
    mismatched = load_scenario(SCENARIO, {"plant.mismatch.positive_wire.resistance": -0.2,
                                          "plant.mismatch.ambient_k": 5.0, "plant.mismatch.natural_frequency": 0.1})
    controllers = [MpcController(MpcConfig(s.scenario, s.models)) for s in (loaded, mismatched)]
    plant = PhysicalPlant(mismatched.scenario, mismatched.models)
    for k in range(50):
        sensed = plant.measure()
        now = k * loaded.scenario.sample_time_s
        ticks = [c.step(now, Measurements.at(now, sensed.deflection_m, sensed.temperature_c, sensed.power_w))
                 for c in controllers]
        assert ticks[0].voltage == ticks[1].voltage
        plant.advance(ticks[0].voltage, loaded.scenario.sample_time_s)


def test_a_wire_of_20_percent_less_resistance_than_modelled_stays_in_the_band_without_adaptation():
    # Before the filtered estimate (one fixed-gain pull on the wire hotter by a hair) this case
    # held the negative wire up to 59.4 degC, 268 K s outside the band (sma bench-thermal). The
    # filter alone, on the model as it is (test_adaptation has the adapted one).
    mismatched = load_scenario(SCENARIO, {f"plant.mismatch.{wire}_wire.resistance": -0.2
                                          for wire in ("positive", "negative")})
    scenario = mismatched.scenario
    plant = PhysicalPlant(scenario, mismatched.models)
    wires = []
    config = MpcConfig(scenario, mismatched.models, adaptation=AdaptationSettings(thermal_adaptation=False))
    run_closed_loop(MpcController(config), plant, scenario.ticks,
                    lambda _: wires.append(plant.wire_temperatures_k.copy()))
    wires_c = np.array(wires) + scenario.ambient_temperature_c
    c = scenario.controller
    violation = (np.clip(wires_c - c.temperature_max_c, 0, None) + np.clip(c.temperature_min_c - wires_c, 0, None))
    assert violation.sum() * scenario.sample_time_s <= 0.5 and wires_c.max() < 55.5

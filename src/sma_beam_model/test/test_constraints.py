"""Constraint rows (eq. 17-19) against simulated thermal predictions and the voltage limits."""

import numpy as np
import pytest

from sma_beam_model.constraints import input_constraints, state_constraints
from sma_beam_model.design import mpc_design
from sma_beam_model.discretize import zoh
from sma_beam_model.errors import ConfigError
from sma_beam_model.prediction import prediction_matrices
from sma_beam_model.scenario import parse_scenario


def rhs(limits, x0):
    """The rows' right-hand side b + E x0 for the state x0."""
    return limits.b + limits.E @ x0


def test_thermal_rows_measure_the_excess_of_simulated_predictions(paper, rng):
    model = zoh(paper.thermal, 0.01)
    horizon = 10
    m_t, n_t = prediction_matrices(model, horizon)
    lower, upper = [0.0, 28.0], [1.0, 33.0]
    limits = state_constraints(m_t, n_t, lower, upper, ["P", "T"], soft=True)
    assert limits.n_rows == 4 * horizon
    for _ in range(10):
        x0 = np.array([rng.uniform(0, 1), rng.uniform(25, 35)])
        u = rng.uniform(-8, 8, size=horizon)
        x, power, temperature = x0, [], []
        for u_i in u:
            x = model.A @ x + model.B[:, 0] * u_i
            power.append(x[0])
            temperature.append(x[1])
        power, temperature = np.array(power), np.array(temperature)
        excess = limits.A @ u - rhs(limits, x0)  # > 0 exactly where a prediction breaks its limit
        expected = {"P upper": power - upper[0], "P lower": lower[0] - power,
                    "T upper": temperature - upper[1], "T lower": lower[1] - temperature}
        for index, name in enumerate(limits.group_names):
            np.testing.assert_allclose(excess[limits.group == index], expected[name], atol=1e-9)


def test_only_given_limits_make_rows(paper):
    m_t, n_t = prediction_matrices(zoh(paper.thermal, 0.01), 5)
    limits = state_constraints(m_t, n_t, [None, None], [None, 30.0], ["P", "T"], soft=False)
    assert limits.group_names == ("T upper",) and limits.n_rows == 5
    none = state_constraints(m_t, n_t, [None, None], [None, None], ["P", "T"], soft=True)
    assert none.n_rows == 0 and none.A.shape == (0, 5)


def test_a_lower_limit_above_the_upper_is_refused(paper):
    m_t, n_t = prediction_matrices(zoh(paper.thermal, 0.01), 5)
    with pytest.raises(ConfigError) as error:
        state_constraints(m_t, n_t, [0.0, 40.0], [1.0, 30.0], ["P", "T"], soft=True)
    assert error.value.field == "T lower"


def test_input_rows_accept_exactly_the_voltage_box(rng):
    limits = input_constraints(8, -7.0, 7.0)
    assert not limits.soft
    for _ in range(50):
        u = rng.uniform(-9, 9, size=8)
        inside = bool(np.all(limits.A @ u <= rhs(limits, np.zeros(0))))
        assert inside == bool(np.all(np.abs(u) <= 7.0))


def test_design_converts_degc_limits_to_temperature_above_ambient(paper):
    scenario = parse_scenario({
        "name": "t", "sample_time_s": 0.01, "duration_s": 1.0, "ambient_temperature_c": 22.0,
        "controller": {"input_weight": 1e-9, "temperature_min_c": 50.0, "temperature_max_c": 55.0,
                       "power_min_w": 0.0, "power_max_w": 1.0}})
    design = mpc_design(scenario, paper)
    limits = design.thermal_limits
    horizon = scenario.controller.horizon
    # With u = 0 and the wire in equilibrium at 52 degC (30 K above ambient), every row has slack.
    power = 30.0 * -paper.thermal.A[1, 1] / paper.thermal.A[1, 0]
    margin = rhs(limits, np.array([power, 30.0])) - limits.A @ np.zeros(horizon)
    by_group = {name: margin[limits.group == i] for i, name in enumerate(limits.group_names)}
    np.testing.assert_allclose(by_group["T upper"], 55.0 - 52.0, atol=1e-9)
    np.testing.assert_allclose(by_group["T lower"], 52.0 - 50.0, atol=1e-9)
    np.testing.assert_allclose(by_group["P upper"], 1.0 - power, atol=1e-12)

"""The Joule model (sma_beam_model.joule) against closed forms from eq. 29's numbers, and its
linearised limits against the model itself."""

import math

import numpy as np
import pytest

from sma_beam_model.catalog import load_model, load_scenario
from sma_beam_model.constraints import HARD_ROW
from sma_beam_model.errors import ConfigError
from sma_beam_model.joule import CHORD_SEGMENTS, JouleLimits, JouleWires, WireBelief
from sma_beam_model.scenario import ThermalKind

# Eq. 29's thermal model: T' = 1.004 P - 2.909e-2 T, P' = 1.830 u, so R = 2 / 1.830,
# m_w c_p = 1 / 1.004 and h_c A_c / (m_w c_p) = 2.909e-2 per second.
R_OHM, CAPACITY_J_K, COOLING_PER_S = 2 / 1.830, 1 / 1.004, 2.909e-2


@pytest.fixture(scope="module")
def wires():
    return JouleWires.from_eq5(load_model("paper-eq29").thermal, 0.01)


def test_parameters_are_read_off_eq5(wires):
    assert wires.resistance_ohm == pytest.approx(R_OHM, rel=1e-12)
    assert wires.heat_capacity_j_k == pytest.approx(CAPACITY_J_K, rel=1e-12)
    assert wires.cooling_per_s == pytest.approx(COOLING_PER_S, rel=1e-12)


def test_each_half_of_the_voltage_heats_its_own_wire_with_u_squared_over_r(wires):
    np.testing.assert_allclose(wires.heating_w(3.0), [9.0 / R_OHM, 0.0])
    np.testing.assert_allclose(wires.heating_w(-2.0), [0.0, 4.0 / R_OHM])
    np.testing.assert_array_equal(wires.heating_w(0.0), [0.0, 0.0])
    np.testing.assert_allclose(wires.heating_w(np.array([1.0, -1.0, 0.0])), [[1 / R_OHM, 0, 0], [0, 1 / R_OHM, 0]])


@pytest.mark.parametrize("voltage_v", [8.0, -5.0, 1.0])
def test_step_response_is_the_first_order_closed_form(wires, voltage_v):
    """T(t) = T_ss + (T0 - T_ss) exp(-t / tau), T_ss = P / (h_c A_c), tau = 34.4 s."""
    start = np.array([28.0, 10.0])
    power = voltage_v**2 / R_OHM
    steady = np.where(np.array([voltage_v > 0, voltage_v < 0]), power / (COOLING_PER_S * CAPACITY_J_K), 0.0)
    for seconds in (0.01, 1.0, 34.4, 100.0):
        steps = round(seconds / 0.01)
        expected = steady + (start - steady) * math.exp(-COOLING_PER_S * steps * 0.01)
        np.testing.assert_allclose(wires.step(start, voltage_v, steps), expected, rtol=1e-9)


def test_steady_state_is_power_over_cooling_and_the_holding_power_inverts_it(wires):
    steady = wires.steady_temperature_k(1.0)
    np.testing.assert_allclose(steady, [1 / R_OHM / (COOLING_PER_S * CAPACITY_J_K), 0.0])
    assert wires.holding_power_w(float(steady[0])) == pytest.approx(1 / R_OHM)
    # Held long enough (20 time constants), stepping reaches it.
    np.testing.assert_allclose(wires.step(np.zeros(2), 1.0, 70_000), steady, rtol=1e-6)


def test_prediction_over_a_plan_is_the_model_stepped_once_per_voltage(wires):
    limits = JouleLimits(wires, 10, 28.0, 33.0, (-8.0, 8.0))
    plan = np.random.default_rng(5).uniform(-8, 8, 10)
    state, expected = np.array([30.0, 29.0]), []
    for u in plan:
        state = wires.step(state, float(u))
        expected.append(state)
    np.testing.assert_allclose(limits.predict_k(np.array([30.0, 29.0]), plan), np.array(expected).T, rtol=1e-12)


def test_tangents_touch_the_model_at_their_plan_and_stay_below_it_elsewhere(wires):
    """P_i is convex in u: its tangent under-estimates it, so the linearised temperatures do too."""
    rng = np.random.default_rng(11)
    limits = JouleLimits(wires, 10, 28.0, 33.0, (-8.0, 8.0))
    temperatures = np.array([31.0, 32.5])
    for floor_v in (0.0, 0.05):
        around = rng.uniform(-8, 8, 10)
        rows, constant = limits.tangent_rows(temperatures, around, floor_v)
        if floor_v == 0.0:
            linear = np.einsum("wjl,l->wj", rows, around) + constant
            np.testing.assert_allclose(linear, limits.predict_k(temperatures, around), rtol=1e-12)
        for _ in range(200):
            u = rng.uniform(-8, 8, 10)
            assert np.all(np.einsum("wjl,l->wj", rows, u) + constant <= limits.predict_k(temperatures, u) + 1e-12)


def test_the_floor_gives_a_wire_the_plan_does_not_heat_a_tangent_that_heats_it(wires):
    limits = JouleLimits(wires, 3, 28.0, 33.0, (-8.0, 8.0))
    rows, _ = limits.tangent_rows(np.zeros(2), np.full(3, -2.0), 0.05)
    assert np.all(rows[0][np.tril_indices(3)] > 0)  # the positive wire: more u, more heat
    rows, _ = limits.tangent_rows(np.zeros(2), np.full(3, -2.0))
    assert not rows[0].any()


def test_the_paper_scenarios_keep_eq5_and_physical_simulation_runs_joule_on_the_physical_plant():
    for name in ("paper-simulation", "paper-experiment"):
        assert load_scenario(name).scenario.thermal.kind is ThermalKind.LINEAR_EQ5
    physical = load_scenario("physical-simulation").scenario
    assert physical.thermal.kind is ThermalKind.JOULE and physical.plant.kind.value == "physical"


def test_power_limits_with_the_joule_model_are_refused_naming_the_field():
    with pytest.raises(ConfigError, match=r"controller\.power_max_w") as error:
        load_scenario("paper-simulation", {"thermal.kind": "joule"})
    assert "u^2/R" in str(error.value)
    with pytest.raises(ConfigError, match=r"thermal\.kind"):
        load_scenario("paper-simulation", {"thermal.kind": "quadratic"})


def chord_heating(limits, u):
    """The least p the chord rows allow for the plan u (and p >= 0): shape (2, np)."""
    rows = limits.rows(soft=True)
    chords = rows.group == HARD_ROW
    a_u, a_aux, b = rows.A[chords], rows.A_aux[chords], rows.b[chords]
    # Each chord row: a_u u - p_(i,l) <= b, so p_(i,l) >= a_u u - b.
    least = np.zeros(a_aux.shape[1])
    np.maximum.at(least, np.argmin(a_aux, axis=1), a_u @ u - b)
    return least.reshape(2, limits.horizon)


def test_the_chords_over_estimate_each_wires_power_and_touch_it_at_their_breakpoints(wires):
    limits = JouleLimits(wires, 10, 28.0, 33.0, (-6.0, 8.0))
    rng = np.random.default_rng(2)
    for _ in range(100):
        u = rng.uniform(-6, 8, 10)
        least, exact = chord_heating(limits, u), wires.heating_w(u)
        assert np.all(least >= exact - 1e-12)
        assert np.all(least - exact <= (8.0 / CHORD_SEGMENTS / 2) ** 2 / R_OHM + 1e-12)
    on_breakpoints = np.array([0.0, 1.0, 4.0, 8.0, -0.75, -3.0, -6.0, 2.0, 5.0, -1.5])
    np.testing.assert_allclose(chord_heating(limits, on_breakpoints), wires.heating_w(on_breakpoints), atol=1e-12)


def test_the_upper_rows_with_the_wires_power_are_the_predicted_temperatures(wires):
    limits = JouleLimits(wires, 10, 28.0, 33.0, (-8.0, 8.0))
    rows = limits.rows(soft=True)
    temperatures, u = np.array([31.0, 32.0]), np.random.default_rng(4).uniform(-8, 8, 10)
    upper = np.array([name.startswith("T upper") for name in rows.group_names])[rows.group] & (rows.group >= 0)
    p = wires.heating_w(u).ravel()
    # Row: A_aux p <= b + E T, i.e. T_i(k+j) - upper <= 0 with T_i(k+j) = A_aux p - E T.
    predicted = rows.A_aux[upper] @ p - rows.E[upper] @ temperatures
    np.testing.assert_allclose(predicted, limits.predict_k(temperatures, u).ravel(), rtol=1e-12)
    assert rows.group_names == ("T upper positive", "T upper negative", "T lower positive", "T lower negative")


def test_the_lower_rows_are_met_by_a_plan_only_if_the_wires_keep_the_limit(wires):
    limits = JouleLimits(wires, 10, 28.0, 33.0, (-8.0, 8.0))
    rng = np.random.default_rng(8)
    temperatures = np.array([28.2, 28.1])
    for _ in range(200):
        around, u = rng.uniform(-8, 8, 10), rng.uniform(-8, 8, 10)
        a, b = limits.lower_rows(temperatures, around)
        if np.all(a @ u <= b):
            assert limits.predict_k(temperatures, u).min() >= 28.0 - 1e-12


def test_the_first_voltage_range_is_where_the_next_step_reaches_the_upper_limit(wires):
    limits = JouleLimits(wires, 10, 28.0, 33.0, (-8.0, 8.0))
    temperatures = np.array([32.9, 32.5])
    low, high = limits.first_voltage_range(temperatures)
    np.testing.assert_allclose(wires.step(temperatures, high)[0], 33.0, rtol=1e-12)
    np.testing.assert_allclose(wires.step(temperatures, low)[1], 33.0, rtol=1e-12)
    # A wire above the limit gets no heat at all; a cold one the whole voltage range.
    assert limits.first_voltage_range(np.array([33.5, 10.0])) == (-8.0, 0.0)


def believed_wires(wires):
    """Wires heating 1.3 and 0.9 times the model's, cooling 0.8 and 1.2 times, the ambient 2 K warmer."""
    decay = np.exp(-wires.cooling_per_s * wires.step_s * np.array([0.8, 1.2]))
    return WireBelief(np.array([1.3, 0.9]), np.array([1.4, 1.0]), np.array([1.2, 0.8]), decay, 2.0,
                      np.array([0.1, 0.2]))


def step_believed(wires, belief, temperatures, plan, factor):
    """The belief's wires stepped one voltage at a time: T' = d + D (T - d) + f g P. The limits let
    a step's heat decay at the model's rate over the horizon: within 1e-4 K of this over 0.1 s."""
    out = []
    for voltage in plan:
        temperatures = (belief.ambient_offset_k + belief.decay * (temperatures - belief.ambient_offset_k)
                        + factor * wires.gain * wires.heating_w(voltage))
        out.append(temperatures)
    return np.array(out).T


def test_a_belief_predicts_its_wires_and_the_upper_bounds_keep_the_most_heating_one_inside_the_margin(wires):
    limits = JouleLimits(wires, 10, 28.0, 33.0, (-8.0, 8.0))
    belief, temperatures = believed_wires(wires), np.array([31.0, 30.0])
    plan = np.random.default_rng(6).uniform(-3, 3, 10)
    np.testing.assert_allclose(limits.predict_k(temperatures, plan, belief),
                               step_believed(wires, belief, temperatures, plan, belief.heating), atol=1e-4)
    # Rows response p_i <= b: with p the wires' heating, the wires heating `heating_high` are at
    # most the upper limit less the margin exactly when the rows hold.
    bounds = limits.upper_bounds(temperatures, belief).reshape(2, 10)
    response = limits.rows(soft=True).A_aux[limits.upper_first:limits.upper_first + 20]
    heating = response @ wires.heating_w(plan).ravel()
    hottest = step_believed(wires, belief, temperatures, plan, belief.heating_high)
    np.testing.assert_allclose(heating.reshape(2, 10) - bounds,
                               (hottest - (33.0 - belief.margin_k[:, None])) / belief.heating_high[:, None], atol=1e-4)
    low, high = limits.first_voltage_range(np.array([32.8, 32.7]), belief)
    for wire, voltage in ((0, high), (1, low)):
        reached = step_believed(wires, belief, np.array([32.8, 32.7]), [voltage], belief.heating_high)[wire, 0]
        assert reached == pytest.approx(33.0 - belief.margin_k[wire], abs=1e-9)


def test_the_lower_rows_of_a_belief_are_met_only_if_its_least_heating_wires_keep_the_limit(wires):
    limits = JouleLimits(wires, 10, 28.0, 33.0, (-8.0, 8.0))
    belief, temperatures = believed_wires(wires), np.array([28.4, 28.3])
    rng = np.random.default_rng(9)
    met = 0
    for _ in range(300):
        around, u = rng.uniform(-8, 8, 10), rng.uniform(-8, 8, 10)
        a, b = limits.lower_rows(temperatures, around, belief)
        if np.all(a @ u <= b):
            met += 1
            coolest = step_believed(wires, belief, temperatures, u, belief.heating_low)
            assert np.all(coolest >= 28.0 + belief.margin_k[:, None] - 1e-4)
    assert met > 0

"""Online thermal adaptation (sma_mpc_controller.adaptation): the filter against wires that differ
from the model by known factors, the limits it gives against the model's, and the closed loop on
the plant the issue's targets name (physical-simulation with the four worst errors together)."""

import numpy as np
import pytest

from sma_beam_model.catalog import load_scenario
from sma_beam_model.joule import JouleLimits, JouleWires
from sma_beam_model.plant import PhysicalPlant
from sma_beam_model.run_figures import excess_integral, settling_time_5pct_s
from sma_beam_model.wire_guard import WireGuardLimits
from sma_mpc_controller.adaptation import HEATING_RANGE, AdaptationSettings, AdaptiveWireEstimator
from sma_mpc_controller.closed_loop import run_closed_loop
from sma_mpc_controller.config import MpcConfig
from sma_mpc_controller.controller import MpcController
from sma_mpc_controller.estimator import EstimatorSettings

SCENARIO = "physical-simulation"
TS = 0.01


@pytest.fixture(scope="module")
def model():
    loaded = load_scenario(SCENARIO)
    return MpcController(MpcConfig(loaded.scenario, loaded.models)).design.joule.wires


def estimator(wires, **settings):
    noise = EstimatorSettings()
    return AdaptiveWireEstimator(wires, AdaptationSettings(**settings), noise.temperature_noise_c,
                                 noise.temperature_process_noise_k)


def drive(estimator_, true_wires, seconds, seed=3, start_k=(28.0, 28.0)):
    """Into two true wires read as the hotter plus noise: 2 V on one wire until it is 0.3 K above
    the other, then on the other, so that each is the hotter in turn, and read while it heats
    (as the MPC holding both in a band has them)."""
    rng = np.random.default_rng(seed)
    temperatures = np.array(start_k)
    estimator_.update(0.0, None, float(temperatures.max()))
    heated = 0
    for _ in range(round(seconds / TS)):
        if temperatures[heated] > temperatures[1 - heated] + 0.3:
            heated = 1 - heated
        voltage = 2.0 if heated == 0 else -2.0
        temperatures = np.array([true_wires[i].step(temperatures, voltage)[i] for i in (0, 1)])
        estimator_.update(voltage, None, float(temperatures.max() + rng.normal(0.0, 0.02)))
    return temperatures


def test_each_wires_heating_is_learned_from_the_hotter_wire_alone(model):
    # Positive wire: R 20 % low (heats 1 / 0.8 = 1.25 times the model's); negative: C 20 % high (1 / 1.2).
    true_wires = (JouleWires.of(model.resistance_ohm * 0.8, model.heat_capacity_j_k, model.cooling_per_s, TS),
                  JouleWires.of(model.resistance_ohm, model.heat_capacity_j_k * 1.2, model.cooling_per_s, TS))
    filter_ = estimator(model)
    truth = drive(filter_, true_wires, 10.0)
    belief = filter_.belief(10)
    # Within 15 %: reading only the hotter wire biases the factors up, by 4-14 % here (several
    # standard deviations), which errs on the safe side of the upper limit: it is kept for the true wire.
    truth_factors = np.array([1.25, 1 / 1.2])
    np.testing.assert_allclose(belief.heating, truth_factors, rtol=0.15)
    assert np.all(belief.heating_high >= truth_factors)
    assert np.all(filter_.estimate(belief).heating_std < 0.04)
    np.testing.assert_allclose(filter_.state.max(), truth.max(), atol=0.1)


def test_while_uncertain_the_limits_are_tighter_than_the_models(model):
    limits = JouleLimits(model, 10, 28.0, 33.0, (-8.0, 8.0))
    filter_ = estimator(model, heating_factor_std=0.3, adaptation_confidence=2.0)
    temperatures = np.array([32.9, 32.9])  # near the upper limit: the first voltage's range is not the whole
    filter_.update(0.0, None, 32.9)
    start = filter_.belief(10)
    np.testing.assert_allclose(start.heating_high, 1.0 + 2 * 0.3)
    np.testing.assert_array_equal(start.heating_low, HEATING_RANGE[0])  # 1 - 2 * 0.3, within the range
    assert np.all(start.margin_k > 0.0)
    # Every upper bound and the first voltage's range are tighter than the exact model's.
    assert np.all(limits.upper_bounds(temperatures, start) < limits.upper_bounds(temperatures, limits.exact))
    low, high = limits.first_voltage_range(temperatures, start)
    exact_low, exact_high = limits.first_voltage_range(temperatures)
    assert exact_low < low < 0.0 < high < exact_high
    # The lower limit asks more of the plan: a plan holding the model's wires at its floor is refused.
    around = np.full(10, 1.0)
    rows, bounds = limits.lower_rows(temperatures, around, start)
    exact_rows, exact_bounds = limits.lower_rows(temperatures, around)
    assert np.all(rows @ around - bounds >= exact_rows @ around - exact_bounds)
    # Learnt on wires as modelled, the factors close in on 1 and the limits on the model's.
    drive(filter_, (model, model), 10.0, start_k=(32.9, 32.9))
    learnt = filter_.belief(10)
    assert np.all(learnt.heating_high < 1.15) and np.all(learnt.heating_low > 0.9)
    assert np.all(learnt.margin_k < 0.1)


def test_estimates_stay_in_their_physical_ranges(model):
    # A wire heating three times the model's: the factor stops at the range's end.
    hot = JouleWires.of(model.resistance_ohm / 3.0, model.heat_capacity_j_k, model.cooling_per_s, TS)
    filter_ = estimator(model)
    drive(filter_, (hot, hot), 3.0)
    assert np.all(filter_.mean[2:4] <= HEATING_RANGE[1])
    assert np.all(filter_.belief(10).heating_high <= HEATING_RANGE[1])


def test_stale_data_forgets_the_temperatures_but_not_what_was_learnt(model):
    filter_ = estimator(model)
    true_wires = (JouleWires.of(model.resistance_ohm * 0.8, model.heat_capacity_j_k, model.cooling_per_s, TS),) * 2
    drive(filter_, true_wires, 5.0)
    learnt = filter_.mean[2:].copy()
    filter_.state = None  # as the controller does on stale data
    assert filter_.update(0.0, None, None) is None
    filter_.update(0.0, None, 31.0)
    np.testing.assert_array_equal(filter_.mean[2:], learnt)
    np.testing.assert_array_equal(filter_.state, [31.0, 31.0])
    filter_.forget()  # as on activation
    filter_.update(0.0, None, 31.0)
    np.testing.assert_array_equal(filter_.mean[2:], [1.0, 1.0, 1.0, 1.0, 0.0])


def test_a_reading_that_jumps_restarts_the_temperatures_and_teaches_the_parameters_nothing(model):
    filter_ = estimator(model)
    drive(filter_, (model, model), 2.0, start_k=(32.9, 32.9))
    learnt = filter_.mean[2:].copy()
    filter_.update(0.0, None, 28.0)  # 5 K below both wires' beliefs, within the noise of neither
    np.testing.assert_array_equal(filter_.state, [28.0, 28.0])
    np.testing.assert_array_equal(filter_.mean[2:], learnt)


def test_bad_adaptation_settings_are_refused_by_name():
    with pytest.raises(ValueError, match="adaptation_confidence"):
        AdaptationSettings(adaptation_confidence=-1.0)
    with pytest.raises(ValueError, match="heating_factor_std"):
        AdaptationSettings(heating_factor_std=0.0)


WORST_FOUR = {**{f"plant.mismatch.{wire}_wire.{name}": error for wire in ("positive", "negative")
                 for name, error in (("resistance", -0.2), ("cooling", -0.3), ("heat_capacity", -0.2))},
              "plant.mismatch.ambient_k": 5.0}


def closed_loop(overrides, adaptation):
    loaded = load_scenario(SCENARIO, overrides)
    scenario = loaded.scenario
    plant = PhysicalPlant(scenario, loaded.models)
    wires = []
    config = MpcConfig(scenario, loaded.models, adaptation=AdaptationSettings(thermal_adaptation=adaptation))
    closed = run_closed_loop(MpcController(config), plant, scenario.ticks,
                             lambda _: wires.append(plant.wire_temperatures_k.copy()))
    wires_c = np.array(wires) + scenario.ambient_temperature_c + scenario.plant.mismatch.ambient_k
    c = scenario.controller
    violation = sum(excess_integral(wires_c[:, i], c.temperature_max_c, True, TS)
                    + excess_integral(wires_c[:, i], c.temperature_min_c, False, TS) for i in (0, 1))
    return closed, wires_c, violation


def test_the_four_worst_errors_together_hold_the_band_with_adaptation_and_not_without():
    exact, _, _ = closed_loop({}, True)
    adapted, wires_c, violation = closed_loop(WORST_FOUR, True)
    _, _, unadapted_violation = closed_loop(WORST_FOUR, False)
    assert violation <= 0.5 < unadapted_violation
    assert wires_c.max() < WireGuardLimits().cutoff_c
    settling = [settling_time_5pct_s(run.time_s, run.deflection_m) for run in (exact, adapted)]
    assert settling[1] <= 1.1 * settling[0]
    # The estimate is in the ticks (mpc_diagnostics): both wires heat 1 / (0.8 * 0.8) of the model's.
    last = adapted.ticks[-1].adaptation
    np.testing.assert_allclose(last.heating, 1 / 0.64, rtol=0.05)

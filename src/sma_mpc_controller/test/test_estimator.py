"""State estimation against simulated truth."""

import numpy as np
import pytest

from sma_beam_model.catalog import load_scenario
from sma_beam_model.design import mpc_design
from sma_mpc_controller.estimator import DeformationEstimator, EstimatorSettings, ThermalEstimator


@pytest.fixture(scope="module")
def design():
    loaded = load_scenario("paper-simulation")
    return mpc_design(loaded.scenario, loaded.models)


def test_kalman_filter_recovers_the_velocity_from_noisy_deflection(design):
    model, rng = design.deformation, np.random.default_rng(1)
    noise = 5e-6
    estimator = DeformationEstimator(model, EstimatorSettings(deflection_noise_m=noise))
    x = np.array([5e-3, 0.0])
    u = 0.0
    errors = []
    for k in range(600):
        estimate = estimator.update(u, x[0] + noise * rng.standard_normal())
        if k > 100:
            errors.append(estimate - x)
        u = 8.0 * np.sin(0.3 * k)
        x = model.A @ x + model.B[:, 0] * u
    errors = np.array(errors)
    velocity_amplitude = 5e-3 * 51.5
    assert np.sqrt(np.mean(errors[:, 1] ** 2)) < 0.01 * velocity_amplitude
    assert np.sqrt(np.mean(errors[:, 0] ** 2)) < noise


def test_filter_gain_is_the_steady_state_kalman_gain(design):
    # The posterior covariance of the gain's Riccati solution makes the gain a fixed point.
    from scipy.linalg import solve_discrete_are
    model = design.deformation
    settings = EstimatorSettings()
    estimator = DeformationEstimator(model, settings)
    ts = model.sample_time_s
    w = np.diag([(settings.process_noise_m_s * ts) ** 2, settings.process_noise_m_s ** 2])
    v = settings.deflection_noise_m ** 2
    prior = solve_discrete_are(model.A.T, model.C.T, w, np.array([[v]]))
    np.testing.assert_allclose(estimator.gain[:, 0], prior[:, 0] / (prior[0, 0] + v), rtol=1e-9)


def test_missing_deflection_is_predicted_by_the_model(design):
    model = design.deformation
    estimator = DeformationEstimator(model, EstimatorSettings())
    estimator.update(0.0, 4e-3)
    state = estimator.state.copy()
    predicted = estimator.update(2.0, None)
    np.testing.assert_allclose(predicted, model.A @ state + model.B[:, 0] * 2.0)


def test_the_thermal_filter_is_initialised_by_both_readings_and_predicts_without_them(design):
    model = design.thermal
    estimator = ThermalEstimator(model, EstimatorSettings())
    assert estimator.update(0.0, 0.3, None) is None  # needs both once
    np.testing.assert_array_equal(estimator.update(0.0, 0.3, 28.0), [0.3, 28.0])
    predicted = model.A @ np.array([0.3, 28.0]) + model.B[:, 0] * 4.0
    np.testing.assert_allclose(estimator.update(4.0, None, None), predicted)


def test_the_thermal_filter_gain_is_the_limit_of_the_kalman_recursion(design):
    # Iterated covariance recursion (independent of scipy's Riccati solver) against the filter.
    model, settings = design.thermal, EstimatorSettings()
    w = np.diag([settings.power_process_noise_w ** 2, settings.temperature_process_noise_k ** 2])
    v = np.diag([settings.power_noise_w ** 2, settings.temperature_noise_c ** 2])
    covariance = np.eye(2)
    for _ in range(20000):
        prior = model.A @ covariance @ model.A.T + w
        gain = prior @ np.linalg.inv(prior + v)
        covariance = (np.eye(2) - gain) @ prior
    estimator = ThermalEstimator(model, settings)
    estimator.update(0.0, 0.5, 28.0)
    predicted = model.A @ estimator.state + model.B[:, 0] * 1.0
    surprise = np.array([0.01, 0.1])
    corrected = estimator.update(1.0, *(predicted + surprise))
    np.testing.assert_allclose(corrected, predicted + gain @ surprise, rtol=1e-6)


def test_thermal_sensor_noise_is_averaged_out(design):
    model, rng = design.thermal, np.random.default_rng(2)
    settings = EstimatorSettings()
    estimator = ThermalEstimator(model, settings)
    x = np.array([0.5, 28.0])
    errors = []
    for k in range(3000):
        u = 2.0 * np.sin(0.01 * k)
        noise = rng.standard_normal(2) * [settings.power_noise_w, settings.temperature_noise_c]
        estimate = estimator.update(u, *(x + noise))
        if k > 500:
            errors.append(estimate - x)
        x = model.A @ x + model.B[:, 0] * u
    rms = np.sqrt(np.mean(np.square(errors), axis=0))
    assert rms[1] < 0.3 * settings.temperature_noise_c and rms[0] < settings.power_noise_w


def test_one_missing_reading_is_filled_by_the_model(design):
    model = design.thermal
    estimator = ThermalEstimator(model, EstimatorSettings())
    estimator.update(0.0, 0.5, 28.0)
    predicted = model.A @ estimator.state + model.B[:, 0] * 2.0
    mixed = estimator.update(2.0, None, float(predicted[1]))  # the temperature as predicted, no power
    np.testing.assert_allclose(mixed, predicted, atol=1e-12)


def test_sensor_noise_costs_paper_simulation_under_0_2_s_of_settling():
    from test_closed_loop import settling_time_s

    from sma_beam_model.plant import make_plant
    from sma_mpc_controller.closed_loop import run_closed_loop
    from sma_mpc_controller.config import MpcConfig
    from sma_mpc_controller.controller import MpcController

    def settling(overrides):
        loaded = load_scenario("paper-simulation", overrides)
        scenario = loaded.scenario
        controller = MpcController(MpcConfig(scenario, loaded.models))
        return settling_time_s(run_closed_loop(controller, make_plant(scenario, loaded.models), scenario.ticks))

    noisy = settling({})  # the scenario's noise: 2 um, 0.02 K, 2 mW
    quiet = settling({"plant.deflection_noise_m": 0.0, "plant.temperature_noise_c": 0.0, "plant.power_noise_w": 0.0})
    assert abs(noisy - quiet) < 0.2

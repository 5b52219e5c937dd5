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


def test_thermal_state_is_measured_where_measured_and_predicted_where_not(design):
    model = design.thermal
    estimator = ThermalEstimator(model)
    assert estimator.update(0.0, 0.3, None) is None  # needs both once
    np.testing.assert_array_equal(estimator.update(0.0, 0.3, 28.0), [0.3, 28.0])
    predicted = model.A @ np.array([0.3, 28.0]) + model.B[:, 0] * 4.0
    np.testing.assert_allclose(estimator.update(4.0, None, None), predicted)
    mixed = estimator.update(4.0, 0.5, None)
    assert mixed[0] == 0.5
    assert mixed[1] == pytest.approx((model.A @ predicted + model.B[:, 0] * 4.0)[1])

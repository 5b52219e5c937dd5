"""The QP: its objective is eq. 14's cost (scaled) plus the penalty; rows and vectors as designed."""

import numpy as np
import pytest

from sma_beam_model.catalog import load_scenario
from sma_beam_model.design import mpc_design
from sma_mpc_controller.qp import INFINITY, MpcQp, QpSettings


@pytest.fixture(scope="module")
def design():
    loaded = load_scenario("paper-simulation")
    return mpc_design(loaded.scenario, loaded.models)


def test_objective_is_the_condensed_cost_over_sigma_plus_the_slack_penalty(design):
    rng = np.random.default_rng(3)
    settings = QpSettings()
    qp = MpcQp(design, settings)
    cost = design.cost
    for _ in range(10):
        x_d, x_t = rng.normal(size=2) * [5e-3, 0.2], np.array([0.5, 30.0])
        qp.update(x_d, x_t)
        u, s = rng.uniform(-8, 8, qp.horizon), rng.uniform(0, 2, qp.n_slacks)
        z = np.concatenate([u, qp.slack_scale * s])
        expected = ((u @ cost.H @ u + 2 * x_d @ cost.G.T @ u) / qp.objective_scale
                    + settings.slack_linear_weight * s.sum() + 0.5 * settings.slack_quadratic_weight * s @ s)
        assert 0.5 * z @ qp.P @ z + qp.q @ z == pytest.approx(expected, rel=1e-9)
        np.testing.assert_allclose(qp.slacks(z), s)


def test_rows_are_the_designs_rows_scaled_and_relax_each_soft_limit_by_its_own_slack(design):
    qp = MpcQp(design, QpSettings())
    limits = design.thermal_limits
    assert qp.slack_groups == ("P upper", "P lower", "T upper", "T lower")
    x_t = np.array([0.4, 27.0])
    qp.update(np.zeros(2), x_t)
    np.testing.assert_allclose(qp.row_upper, qp.row_scale * (limits.b + limits.E @ x_t))
    np.testing.assert_allclose(np.linalg.norm(qp.A[:, : qp.horizon], axis=1), 1.0)
    u = np.random.default_rng(4).uniform(-8, 8, qp.horizon)
    for group in range(4):
        s = np.zeros(4)
        s[group] = 1.5
        lhs = qp.A @ np.concatenate([u, qp.slack_scale * s])
        np.testing.assert_allclose(lhs, qp.row_scale * (limits.A @ u - 1.5 * (limits.group == group)))


def test_voltage_limits_are_bounds_and_slacks_are_nonnegative(design):
    qp = MpcQp(design, QpSettings())
    np.testing.assert_array_equal(qp.lower_bounds, [-8.0] * 10 + [0.0] * 4)
    np.testing.assert_array_equal(qp.upper_bounds, [8.0] * 10 + [INFINITY] * 4)


def test_without_thermal_limits_there_are_no_slacks_or_rows():
    loaded = load_scenario("paper-experiment")
    qp = MpcQp(mpc_design(loaded.scenario, loaded.models), QpSettings())
    assert qp.n_slacks == 0 and qp.A.shape == (0, 10) and qp.n_variables == 10


def test_hard_thermal_limits_have_rows_but_no_slacks():
    loaded = load_scenario("paper-simulation", {"controller.soft_state_limits": False})
    qp = MpcQp(mpc_design(loaded.scenario, loaded.models), QpSettings())
    assert qp.n_slacks == 0 and qp.A.shape == (40, 10)


def test_objective_is_normalised_to_order_one(design):
    qp = MpcQp(design, QpSettings())
    assert np.max(np.diag(qp.P[:10, :10])) == pytest.approx(1.0)

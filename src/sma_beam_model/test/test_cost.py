"""The dual-mode cost: P_f solves eq. 13, and H, G, F reproduce eq. 12 evaluated directly."""

import numpy as np
import pytest
from scipy.linalg import solve_discrete_are

from sma_beam_model.cost import dual_mode_cost
from sma_beam_model.discretize import zoh
from sma_beam_model.errors import ConfigError

CASES = {  # (Ts, output weight, R): the two paper designs and one in between
    "paper-simulation": (0.01, 1.0, 1e-9),
    "paper-experiment": (0.001, 1e6, 1e-4),
    "moderate": (0.005, 1.0, 1e-6),
}


def design(paper, case, horizon=10):
    ts, weight, r = CASES[case]
    model = zoh(paper.deformation, ts)
    q = weight * model.C.T @ model.C
    return model, dual_mode_cost(model, q, np.array([[r]]), horizon)


def eq12_directly(model, q, r, p_f, x0, u):
    """sum_{i=0}^{np-1} x'Qx + u'Ru + x(np)' P_f x(np), by simulating the model."""
    x, total = x0, 0.0
    for u_i in u:
        total += x @ q @ x + r[0, 0] * u_i**2
        x = model.A @ x + model.B[:, 0] * u_i
    return total + x @ p_f @ x


@pytest.mark.parametrize("case", CASES)
def test_terminal_weight_solves_eq13(paper, case):
    model, cost = design(paper, case)
    closed = model.A + model.B @ cost.K
    residual = cost.P_f - closed.T @ cost.P_f @ closed - (cost.Q + cost.K.T @ cost.R @ cost.K)
    assert np.max(np.abs(residual)) <= 1e-9 * np.max(np.abs(cost.P_f))


@pytest.mark.parametrize("case", CASES)
def test_with_the_lq_gain_the_terminal_weight_is_the_riccati_solution(paper, case):
    model, cost = design(paper, case)
    riccati = solve_discrete_are(model.A, model.B, cost.Q, cost.R)
    np.testing.assert_allclose(cost.P_f, riccati, rtol=1e-6)


@pytest.mark.parametrize("case", CASES)
def test_condensed_cost_reproduces_eq12(paper, rng, case):
    model, cost = design(paper, case)
    for _ in range(20):
        x0 = rng.normal(size=2) * [5e-3, 0.25]
        u = rng.uniform(-8, 8, size=cost.horizon)
        direct = eq12_directly(model, cost.Q, cost.R, cost.P_f, x0, u)
        condensed = u @ cost.H @ u + 2 * x0 @ cost.G.T @ u + x0 @ cost.F @ x0
        assert condensed == pytest.approx(direct, rel=1e-9)


@pytest.mark.parametrize("case", CASES)
def test_unconstrained_dual_mode_optimum_is_the_lq_law(paper, rng, case):
    # With P_f from the LQ gain, the unconstrained minimiser's first input is u = K x0.
    _, cost = design(paper, case)
    x0 = np.array([5e-3, -0.1])
    u_opt = -np.linalg.solve(cost.H, cost.G @ x0)
    assert u_opt[0] == pytest.approx((cost.K @ x0)[0], rel=1e-6)


def test_cost_refuses_a_singular_input_weight(paper):
    model = zoh(paper.deformation, 0.01)
    with pytest.raises(ConfigError) as error:
        dual_mode_cost(model, model.C.T @ model.C, np.array([[0.0]]), 10)
    assert error.value.field == "R"


def test_cost_refuses_an_indefinite_state_weight(paper):
    model = zoh(paper.deformation, 0.01)
    with pytest.raises(ConfigError) as error:
        dual_mode_cost(model, -np.eye(2), np.array([[1e-9]]), 10)
    assert error.value.field == "Q"

"""Prediction matrices M, N (eq. 9-11) against step-by-step simulation."""

import numpy as np
import pytest

from sma_beam_model.discretize import zoh
from sma_beam_model.prediction import prediction_matrices


@pytest.mark.parametrize("horizon", [1, 3, 10, 25])
@pytest.mark.parametrize("part", ["deformation", "thermal"])
def test_prediction_matrices_reproduce_simulation(paper, rng, part, horizon):
    model = zoh(getattr(paper, part), 0.01)
    big_m, big_n = prediction_matrices(model, horizon)
    assert big_m.shape == (2 * horizon, 2) and big_n.shape == (2 * horizon, horizon)
    for _ in range(5):
        x0 = rng.normal(size=2) * [5e-3, 0.2]
        u = rng.uniform(-8, 8, size=horizon)
        x, simulated = x0, []
        for k in range(horizon):
            x = model.A @ x + model.B[:, 0] * u[k]
            simulated.append(x)
        np.testing.assert_allclose(big_m @ x0 + big_n @ u, np.concatenate(simulated), rtol=1e-10,
                                   atol=1e-15)


def test_future_inputs_do_not_act_on_past_states(paper):
    _, big_n = prediction_matrices(zoh(paper.deformation, 0.01), 6)
    for row in range(6):
        assert np.all(big_n[2 * row:2 * row + 2, row + 1:] == 0)

"""Prediction matrices (eq. 9-11): stacked future states from the state now and the future inputs.

    [x(k+1); ...; x(k+np)] = M x(k) + N [u(k); ...; u(k+np-1)]
"""

from __future__ import annotations

import numpy as np

from .statespace import Matrix, StateSpace
from .typed_config import require


def prediction_matrices(model: StateSpace, horizon: int) -> tuple[Matrix, Matrix]:
    """M (np*n, n) and N (np*n, np*m) of a discrete model over `horizon` steps (Rossiter, 2003)."""
    require(model.is_discrete, "model", "prediction needs a discrete model")
    require(horizon >= 1, "horizon", f"must be at least 1, got {horizon}")
    n, m = model.n_states, model.n_inputs
    powers = [np.eye(n)]
    for _ in range(horizon):
        powers.append(model.A @ powers[-1])
    big_m = np.vstack(powers[1:])
    big_n = np.zeros((horizon * n, horizon * m))
    for row in range(horizon):
        for col in range(row + 1):
            big_n[row * n:(row + 1) * n, col * m:(col + 1) * m] = powers[row - col] @ model.B
    big_m.setflags(write=False)
    big_n.setflags(write=False)
    return big_m, big_n

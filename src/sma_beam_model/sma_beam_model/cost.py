"""The dual-mode quadratic cost (eq. 12-16) and its terminal weight.

    J = sum_{i=0}^{np-1} (x(k+i)' Q x(k+i) + u(k+i)' R u(k+i)) + x(k+np)' P_f x(k+np)
      = u' H u + 2 x0' G' u + x0' F x0                                   (eq. 14)

P_f solves eq. 13, P_f - (A + B K)' P_f (A + B K) = Q + K' R K, for the LQ gain K (u = K x), so
the cost beyond the horizon is that of the unconstrained LQ regulator (Scokaert and Rawlings).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy.linalg import block_diag, solve_discrete_are, solve_discrete_lyapunov

from .prediction import prediction_matrices
from .statespace import Matrix, StateSpace
from .typed_config import require


@dataclass(frozen=True)
class DualModeCost:
    """Condensed cost of eq. 14 over `horizon` steps; shapes H (np, np), G (np, n), F (n, n)."""

    Q: Matrix
    R: Matrix
    K: Matrix  # LQ gain, u = K x
    P_f: Matrix  # terminal weight of eq. 13
    H: Matrix
    G: Matrix
    F: Matrix
    horizon: int


def lq_gain(model: StateSpace, q: Matrix, r: Matrix) -> Matrix:
    """The infinite-horizon discrete LQ gain K (u = K x) from the Riccati equation."""
    p = solve_discrete_are(model.A, model.B, q, r)
    b = model.B
    return np.asarray(-np.linalg.solve(r + b.T @ p @ b, b.T @ p @ model.A), dtype=np.float64)


def terminal_weight(model: StateSpace, q: Matrix, r: Matrix, k: Matrix) -> Matrix:
    """P_f solving eq. 13 for a stabilising gain K."""
    closed = model.A + model.B @ k
    require(bool(np.max(np.abs(np.linalg.eigvals(closed))) < 1.0), "K", "does not stabilise the model")
    p_f = solve_discrete_lyapunov(closed.T, q + k.T @ r @ k)
    return (p_f + p_f.T) / 2


def dual_mode_cost(model: StateSpace, q: ArrayLike, r: ArrayLike, horizon: int) -> DualModeCost:
    """H, G, F of eq. 14-16 with the LQ terminal weight, for a discrete model."""
    q, r = np.atleast_2d(np.asarray(q, dtype=float)), np.atleast_2d(np.asarray(r, dtype=float))
    require(q.shape == (model.n_states,) * 2, "Q", f"must be {model.n_states}x{model.n_states}")
    require(r.shape == (model.n_inputs,) * 2, "R", f"must be {model.n_inputs}x{model.n_inputs}")
    require(bool(np.all(np.linalg.eigvalsh((q + q.T) / 2) >= -1e-12)), "Q", "must be positive semidefinite")
    require(bool(np.all(np.linalg.eigvalsh((r + r.T) / 2) > 0)), "R", "must be positive definite")
    k = lq_gain(model, q, r)
    p_f = terminal_weight(model, q, r, k)
    m, n = prediction_matrices(model, horizon)
    state_weights = block_diag(*([q] * (horizon - 1) + [p_f]))
    h = n.T @ state_weights @ n + np.kron(np.eye(horizon), r)
    g = n.T @ state_weights @ m
    f = m.T @ state_weights @ m + q
    h = (h + h.T) / 2
    for matrix in (q, r, k, p_f, h, g, f):
        matrix.setflags(write=False)
    return DualModeCost(Q=q, R=r, K=k, P_f=p_f, H=h, G=g, F=f, horizon=horizon)

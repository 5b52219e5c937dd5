"""Input and thermal-state constraints over the horizon (eq. 17-19), as rows A u <= b + E x0
(with the Joule model, + A_aux p: see `sma_beam_model.joule`).

Input limits are hard. State limits on the thermal model's predictions may be soft: the QP may
relax a soft row by a slack that it pays for (see sma_mpc_controller.qp).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .statespace import Matrix
from .typed_config import require

HARD_ROW = -1  # the group of a row that is never relaxed, even among soft limits


@dataclass(frozen=True)
class LinearConstraints:
    """Rows A u + A_aux p <= b + E x0; shapes A (m, np), b (m,), E (m, n), A_aux (m, n_aux).

    p are auxiliary variables of the QP beside the voltages (none but with the Joule model).
    `group[i]` says which limit row i belongs to, as an index into `group_names` (for example
    "T upper"), so that a soft limit can take one slack for its whole horizon; HARD_ROW: none.
    """

    A: Matrix
    b: Matrix
    E: Matrix
    soft: bool
    group: np.ndarray
    group_names: tuple[str, ...]
    A_aux: Matrix

    @property
    def n_rows(self) -> int:
        return int(self.A.shape[0])


def input_constraints(horizon: int, u_min: float, u_max: float) -> LinearConstraints:
    """Hard voltage limits u_min <= u(k+i) <= u_max for every step of the horizon (eq. 18, left)."""
    require(u_min < u_max, "u_min", f"must be below u_max ({u_min} >= {u_max})")
    eye = np.eye(horizon)
    a = np.vstack([eye, -eye])
    b = np.concatenate([np.full(horizon, u_max), np.full(horizon, -u_min)])
    group = np.repeat([0, 1], horizon)
    return frozen_constraints(a, b, np.zeros((2 * horizon, 0)), False, group, ("u upper", "u lower"))


def state_constraints(
    big_m: Matrix,
    big_n: Matrix,
    lower: list[float | None],
    upper: list[float | None],
    names: list[str],
    soft: bool,
) -> LinearConstraints:
    """Limits lower[j] <= x_j(k+i) <= upper[j], i = 1..np, on predictions M x0 + N u (eq. 18, right).

    None means no limit on that side. Rows: for each limited (state, side), one per step.
    """
    n = len(names)
    require(len(lower) == n and len(upper) == n, "limits", f"need one lower and upper per state ({n})")
    horizon = big_m.shape[0] // n
    rows_a: list[Matrix] = []
    rows_b: list[Matrix] = []
    rows_e: list[Matrix] = []
    group: list[int] = []
    group_names: list[str] = []
    for j in range(n):
        lo, hi = lower[j], upper[j]
        if lo is not None and hi is not None:
            require(lo < hi, f"{names[j]} lower", f"must be below the upper limit ({lo} >= {hi})")
        for side, limit, sign in (("upper", hi, 1.0), ("lower", lo, -1.0)):
            if limit is None:
                continue
            rows = slice(j, horizon * n, n)
            rows_a.append(sign * big_n[rows])
            rows_b.append(np.full(horizon, sign * limit))
            rows_e.append(-sign * big_m[rows])
            group.extend([len(group_names)] * horizon)
            group_names.append(f"{names[j]} {side}")
    if not rows_a:
        cols = big_n.shape[1]
        return frozen_constraints(np.zeros((0, cols)), np.zeros(0), np.zeros((0, n)), soft, np.zeros(0, int), ())
    return frozen_constraints(np.vstack(rows_a), np.concatenate(rows_b), np.vstack(rows_e), soft,
                   np.array(group), tuple(group_names))


def frozen_constraints(a: Matrix, b: Matrix, e: Matrix, soft: bool, group: np.ndarray,
                       names: tuple[str, ...], aux: Matrix | None = None) -> LinearConstraints:
    aux = np.zeros((a.shape[0], 0)) if aux is None else aux
    for array in (a, b, e, group, aux):
        array.setflags(write=False)
    return LinearConstraints(a, b, e, soft, group, names, aux)

"""The high-accuracy reference: quadprog's dense Goldfarb-Idnani active set, rebuilt every solve.

Exact to round-off; used by the tests and `sma bench` to judge the fast back ends, not by the node.
"""

from __future__ import annotations

import numpy as np
import quadprog

from .qp import INFINITY, MpcQp
from .solver import SolveResult
from .status import SolverStatus


class ReferenceSolver:
    name = "reference"

    def __init__(self, qp: MpcQp) -> None:
        self._qp = qp

    def solve(self) -> SolveResult:
        qp = self._qp
        eye = np.eye(qp.n_variables)
        has_lower, has_upper = qp.lower_bounds > -INFINITY, qp.upper_bounds < INFINITY
        # quadprog: minimise 1/2 z'Gz - a'z subject to C'z >= b.
        rows = np.vstack([eye[has_lower], -eye[has_upper], -qp.A])
        bounds = np.concatenate([qp.lower_bounds[has_lower], -qp.upper_bounds[has_upper], -qp.row_upper])
        try:
            z, objective, _, _, iterations, _ = quadprog.solve_qp(qp.P, -qp.q, rows.T, bounds, 0)
        except ValueError as error:
            inconsistent = "inconsistent" in str(error)
            status = SolverStatus.INFEASIBLE if inconsistent else SolverStatus.NUMERICAL_ERROR
            return SolveResult(np.full(qp.n_variables, np.nan), status, 0, float("nan"))
        return SolveResult(z, SolverStatus.SOLVED, int(iterations[0]), float(objective))

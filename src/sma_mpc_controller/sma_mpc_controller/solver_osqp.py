"""OSQP (ADMM, first order): set up once, vectors updated in place each tick, warm started.

Tolerance 1e-6 with solution polishing: at eps 1e-3 OSQP was wrong by up to 4 V in the planned
inputs of the paper-simulation QP; without polishing it was off by 2.6e-3 V at 1e-6, with it by
4e-5 V on the stored problems. Cold, the first problem needs more than 4,000 iterations, hence 10,000.
SOLVED_INACCURATE is not trusted: it maps to a numerical error, so the safety layer falls back
instead of applying it. (OSQP 1.1.3 prints "Polishing not needed" when no limit is active.)
"""

from __future__ import annotations

import numpy as np
import osqp
import scipy.sparse as sparse

from .qp import MpcQp
from .solver import SolveResult
from .status import SolverStatus

_STATUS = {
    osqp.SolverStatus.OSQP_SOLVED: SolverStatus.SOLVED,
    osqp.SolverStatus.OSQP_MAX_ITER_REACHED: SolverStatus.MAX_ITERATIONS,
    osqp.SolverStatus.OSQP_TIME_LIMIT_REACHED: SolverStatus.MAX_ITERATIONS,
    osqp.SolverStatus.OSQP_PRIMAL_INFEASIBLE: SolverStatus.INFEASIBLE,
    osqp.SolverStatus.OSQP_PRIMAL_INFEASIBLE_INACCURATE: SolverStatus.INFEASIBLE,
}


class OsqpSolver:
    name = "osqp"

    def __init__(self, qp: MpcQp, tolerance: float = 1e-6, max_iterations: int = 10_000) -> None:
        self._qp = qp
        self._n_bounds = qp.n_variables
        constraints = sparse.vstack([sparse.eye(qp.n_variables), sparse.csc_matrix(qp.A)], format="csc")
        self._upper = np.concatenate([qp.upper_bounds, qp.row_upper])
        lower = np.concatenate([qp.lower_bounds, qp.row_lower])
        self._solver = osqp.OSQP()
        self._solver.setup(P=sparse.triu(qp.P, format="csc"), q=qp.q, A=constraints, l=lower, u=self._upper,
                           eps_abs=tolerance, eps_rel=tolerance, polishing=True, warm_starting=True,
                           max_iter=max_iterations, verbose=False)

    def solve(self) -> SolveResult:
        self._upper[self._n_bounds:] = self._qp.row_upper
        self._solver.update(q=self._qp.q, u=self._upper)
        result = self._solver.solve(raise_error=False)
        status = _STATUS.get(osqp.SolverStatus(result.info.status_val), SolverStatus.NUMERICAL_ERROR)
        return SolveResult(result.x, status, result.info.iter, result.info.obj_val)

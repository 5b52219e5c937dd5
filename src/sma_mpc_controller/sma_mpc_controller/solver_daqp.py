"""DAQP (dense dual active set): set up once, vectors updated each tick, warm started.

DAQP keeps its working set between `update()` and `solve()` when `sense` is not passed again, so
each tick starts from the previous tick's active set. Rows and bounds that vary (the Joule
model's) are passed again with the vectors.
"""

from __future__ import annotations

import daqp
import numpy as np

from .qp import MpcQp
from .solver import SolveResult
from .status import SolverStatus

# DAQP's exit flags (daqp/include/constants.h); any other flag is a numerical failure.
_STATUS = {1: SolverStatus.SOLVED, 2: SolverStatus.SOLVED, -1: SolverStatus.INFEASIBLE,
           -4: SolverStatus.MAX_ITERATIONS, -7: SolverStatus.MAX_ITERATIONS}


class DaqpSolver:
    name = "daqp"

    def __init__(self, qp: MpcQp) -> None:
        self._qp = qp
        self._n_bounds = qp.n_variables
        self._upper = np.concatenate([qp.upper_bounds, qp.row_upper])
        self._lower = np.concatenate([qp.lower_bounds, qp.row_lower])
        self._model = daqp.Model()
        exitflag, _ = self._model.setup(qp.P, qp.q, qp.A, self._upper, self._lower)
        if exitflag < 0:
            raise RuntimeError(f"DAQP setup failed with exit flag {exitflag}")

    def solve(self) -> SolveResult:
        self._upper[self._n_bounds:] = self._qp.row_upper
        if self._qp.varying_rows:
            self._upper[: self._n_bounds] = self._qp.upper_bounds
            self._lower[: self._n_bounds] = self._qp.lower_bounds
            self._model.update(A=self._qp.A, f=self._qp.q, bupper=self._upper, blower=self._lower)
        else:
            self._model.update(f=self._qp.q, bupper=self._upper)
        z, objective, exitflag, info = self._model.solve()
        status = _STATUS.get(exitflag, SolverStatus.NUMERICAL_ERROR)
        return SolveResult(z, status, info["iterations"], objective)

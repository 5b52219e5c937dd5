"""The registry of QP back ends: the rest of the code names a back end only by its key here.

A back end's library is imported only when that back end is set up, so that a missing optional
library (quadprog is a test dependency) breaks that back end alone, with an error naming it,
and never the node.
"""

from __future__ import annotations

import importlib

from sma_beam_model.errors import ConfigError

from .qp import MpcQp
from .solver import QpSolver, SolverFactory


class SolverUnavailableError(ConfigError):
    """The chosen QP back end's library is not installed: a setting the user can change."""

    def __init__(self, package: str) -> None:
        super().__init__("solver", f"this QP back end needs the Python package {package!r}, which is not installed")


def _lazy(module: str, class_name: str) -> SolverFactory:
    def make(qp: MpcQp) -> QpSolver:
        try:
            backend = importlib.import_module(f"{__package__}.{module}")
        except ImportError as error:
            raise SolverUnavailableError(str(error.name)) from None
        solver: QpSolver = getattr(backend, class_name)(qp)
        return solver

    return make


SOLVERS: dict[str, SolverFactory] = {
    "daqp": _lazy("solver_daqp", "DaqpSolver"),
    "osqp": _lazy("solver_osqp", "OsqpSolver"),
    "reference": _lazy("solver_reference", "ReferenceSolver"),
}
DEFAULT_SOLVER = "daqp"
# The back ends that read the QP's rows again at each solve, as the Joule model needs
# (`MpcQp.varying_rows`); the others are set up once for fixed rows.
VARYING_ROWS_SOLVERS = frozenset({"daqp", "reference"})

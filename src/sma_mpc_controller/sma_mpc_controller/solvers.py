"""The registry of QP back ends: the rest of the code names a back end only by its key here."""

from __future__ import annotations

from .qp import MpcQp
from .solver import QpSolver, SolverFactory
from .solver_daqp import DaqpSolver
from .solver_osqp import OsqpSolver
from .solver_reference import ReferenceSolver

SOLVERS: dict[str, SolverFactory] = {
    DaqpSolver.name: DaqpSolver,
    OsqpSolver.name: OsqpSolver,
    ReferenceSolver.name: ReferenceSolver,
}
DEFAULT_SOLVER = DaqpSolver.name


def make_solver(name: str, qp: MpcQp) -> QpSolver:
    """A back end set up on `qp`; KeyError-free: an unknown name is a ValueError naming the choices."""
    try:
        factory = SOLVERS[name]
    except KeyError:
        raise ValueError(f"unknown solver {name!r} (choose from {', '.join(SOLVERS)})") from None
    return factory(qp)

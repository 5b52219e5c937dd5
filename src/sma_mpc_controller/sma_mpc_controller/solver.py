"""The one small interface every QP back end implements."""

from __future__ import annotations

from typing import NamedTuple, Protocol

from sma_beam_model.statespace import Matrix

from .qp import MpcQp
from .status import SolverStatus


class SolveResult(NamedTuple):
    """A back end's answer: the decision vector z = [u; s], the project status and the effort."""

    z: Matrix
    status: SolverStatus
    iterations: int
    objective: float  # 1/2 z'Pz + q'z at z


class QpSolver(Protocol):
    """Set up once on an `MpcQp`; `solve()` reads the QP's current vectors (after `qp.update`)."""

    name: str

    def solve(self) -> SolveResult: ...


class SolverFactory(Protocol):
    def __call__(self, qp: MpcQp) -> QpSolver: ...

"""The project's solver status, to which every back end maps its own."""

import enum


class SolverStatus(enum.IntEnum):
    """Values mirror the STATUS_* constants of sma_interfaces/MpcDiagnostics."""

    SOLVED = 0
    MAX_ITERATIONS = 1
    INFEASIBLE = 2
    NUMERICAL_ERROR = 3  # the solver failed or returned a non-finite solution
    NOT_SOLVED = 4  # no solve this tick (e.g. the safety layer acted before the solver)
    INVALID_SOLUTION = 5  # flagged solved, but outside the QP's own bounds or constraints

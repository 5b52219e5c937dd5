"""The Joule model's lower temperature limit and first voltage in the QP, tick by tick.

Of `sma_beam_model.joule.JouleLimits`' rows, only the lower limit's depend on a plan: tangents of
each wire's convex P_i around a plan (a tangent under-estimates P_i, so a plan that meets them
meets the limit on the wires). A tick starts from its last plan shifted by one step; where the
limit binds and the answer moved far from the plan the tangents touch, they are taken again at
the answer and the QP solved again, up to `LOWER_LIMIT_ROUNDS` solves. The upper limit's rows (chords) are fixed;
beside them u(k), the voltage applied, is bounded exactly: T_i(k+1) <= T_max holds on a range of
u(k) that always contains 0 V.
"""

from __future__ import annotations

import numpy as np

from sma_beam_model.joule import JouleLimits, WireBelief
from sma_beam_model.statespace import Matrix

from .qp import MpcQp
from .safety import all_finite
from .solver import QpSolver, SolveResult
from .status import SolverStatus

LOWER_LIMIT_ROUNDS = 3
MOVED_V = 0.25  # an answer this far from the tangents' plan (at any step) is linearised again
BINDING_K = 1e-3  # a lower-limit row this close to its limit (tangent's temperature) binds


class JouleRows:
    """Writes the plan-dependent parts of `qp` for the wires' temperatures of each tick."""

    def __init__(self, qp: MpcQp, limits: JouleLimits) -> None:
        self._qp, self._limits = qp, limits
        self._around_v = np.zeros(limits.horizon)

    def solve(self, solver: QpSolver, temperatures_k: Matrix,
              belief: WireBelief | None = None) -> tuple[SolveResult, int]:
        """The tick's QP for the wires' temperatures above ambient (differing from the model as
        `belief` says, if given), solved in as many rounds as its lower limit takes; and the
        solver iterations of all of them."""
        limits = self._limits
        if limits.upper_k is not None:
            self._qp.bound_first_voltage(*limits.first_voltage_range(temperatures_k, belief))
            if belief is not None:  # else MpcQp.update wrote the model's
                self._qp.write_bounds(limits.upper_first, limits.upper_bounds(temperatures_k, belief))
        if limits.lower_k is None or self._qp.floor_yielded:
            result = solver.solve()
            return result, result.iterations
        around, iterations = self._around_v.copy(), 0
        for _ in range(LOWER_LIMIT_ROUNDS):
            rows, bounds = limits.lower_rows(temperatures_k, around, belief)
            self._qp.write_rows(limits.lower_first, rows, bounds)
            result = solver.solve()
            iterations += result.iterations
            if result.status is not SolverStatus.SOLVED or not all_finite(result.z):
                break
            plan = result.z[: limits.horizon]
            # Tangents that do not bind leave the answer as it would be without them.
            binding = np.min(bounds - rows @ plan) <= BINDING_K
            if not binding or np.max(np.abs(plan - around)) <= MOVED_V:
                break
            around = plan.copy()
        return result, iterations

    def remember(self, plan: Matrix) -> None:
        """The tick's plan: shifted by one step, the next tick's linearisation point."""
        self._around_v[:-1] = plan[1:]
        self._around_v[-1] = plan[-1]

    def forget(self) -> None:
        """Start the next tick from u = 0 (after a failure or on activation)."""
        self._around_v[:] = 0.0

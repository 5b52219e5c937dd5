"""The QP of the paper's algorithm (Sect. 3.5), built once per design; each tick only vectors change.

Decision variables z = [u(k) .. u(k+np-1), kappa s_1 .. kappa s_g, p]: the np future voltages,
one slack per soft thermal limit (P upper, P lower, T upper, T lower: an L-infinity slack over
the horizon, in K or W), scaled by kappa, and with the Joule model its auxiliary variables p >= 0
(each wire's heating per step, see sma_beam_model.joule; their rows are never relaxed).

    minimise    J(u) / sigma + rho 1's + w s's
    subject to  u_min <= u <= u_max                         hard voltage limits (eq. 18, left)
                0 <= s
                A_t u - S s <= b_t + E_t x_t                thermal limits (eq. 18, right), S picks
                                                            each row's slack; no S if limits are hard

sigma scales the objective to order one: H is about 1e-9 in SI units, and solvers with absolute
tolerances stop at once on it (OSQP did, flagging a wrong answer solved). With rho above the limits' multipliers the
penalty is exact: the slack is zero whenever the limits can be met. Only q (from the deformation
state) and the thermal rows' upper bounds (from the thermal state) change per tick.

rho has to be large: within a 10-step horizon u moves T by about 1e-3 K/V, so the limits'
multipliers are about 1e4-1e5 per K (rho = 1e4 let T sag 1.3 K below its lower limit in the
paper-simulation run, rho >= 1e5 held it within 0.06 K). kappa keeps such a QP well scaled for
first-order solvers: OSQP reached its iteration limit on every tick with kappa = 1 and solved
998 of 1000 with kappa = 1e4; DAQP's answers did not change.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sma_beam_model.constraints import HARD_ROW
from sma_beam_model.design import MpcDesign
from sma_beam_model.settings import check_ranges, setting
from sma_beam_model.statespace import Matrix

INFINITY = 1e30  # "no bound", as OSQP and DAQP both read it
FLOOR_GROUP = "T lower"  # the slack groups of the lower temperature limit (both wires' with the Joule model)
# The Joule model's auxiliary variables (each wire's heating per step, W) need a little weight
# of their own to keep P positive definite; tiny against the deformation cost, whose diagonal
# is normalised to one per V^2.
AUX_QUADRATIC_WEIGHT = 1e-6


@dataclass(frozen=True)
class QpSettings:
    """How soft limits are priced, in the QP's normalised objective units."""

    slack_linear_weight: float = setting(1e6, "Exact-penalty weight (rho) of a soft limit's excess, per K or W, "
                                         "in the QP's normalised units", low=1e-3, high=1e12,
                                         parameter="soft_penalty")
    slack_quadratic_weight: float = 1.0  # w: keeps P positive definite (DAQP cycles with w << 1)
    slack_scale: float = 1e4  # kappa: the QP's slack variables are kappa s

    def __post_init__(self) -> None:
        check_ranges(self)


class MpcQp:
    """The QP data, with `update()` writing the state-dependent vectors in place."""

    def __init__(self, design: MpcDesign, settings: QpSettings) -> None:
        cost, limits = design.cost, design.thermal_limits
        self.horizon = h = cost.horizon
        soft = limits.soft and limits.n_rows > 0
        self.n_slacks = len(limits.group_names) if soft else 0
        self.n_aux = int(limits.A_aux.shape[1])
        n = h + self.n_slacks + self.n_aux
        self.objective_scale = float(np.max(np.diag(2 * cost.H)))
        slacks = slice(h, h + self.n_slacks)
        self._aux = slice(h + self.n_slacks, n)

        self.P = np.zeros((n, n))
        self.P[:h, :h] = 2 * cost.H / self.objective_scale
        self.slack_scale = settings.slack_scale
        self.P[slacks, slacks] = settings.slack_quadratic_weight / self.slack_scale**2 * np.eye(self.n_slacks)
        self.P[self._aux, self._aux] = AUX_QUADRATIC_WEIGHT * np.eye(self.n_aux)
        self._state_to_q = 2 * cost.G / self.objective_scale
        self.q = np.zeros(n)
        self.q[slacks] = settings.slack_linear_weight / self.slack_scale

        u_min, u_max = design.voltage_limits
        self.lower_bounds = np.concatenate([np.full(h, u_min), np.zeros(self.n_slacks + self.n_aux)])
        self.upper_bounds = np.concatenate([np.full(h, u_max), np.full(self.n_slacks + self.n_aux, INFINITY)])
        self.row_scale = np.ones(limits.n_rows)

        # For checking an answer: every bound and row as one system G z <= h. A is a view of G's
        # last rows and row_upper of h's, so that `update` and `write_rows` keep the check current.
        n_rows = limits.n_rows
        eye = np.eye(n)
        self._check_matrix = np.vstack([eye[:h], -eye, np.zeros((n_rows, n))])
        self.A = self._check_matrix[self._check_matrix.shape[0] - n_rows:]
        self._check_bounds = np.concatenate([self.upper_bounds[:h], -self.lower_bounds, np.zeros(n_rows)])
        self._check_values = np.zeros(self._check_bounds.size)
        self.row_upper = self._check_bounds[self._check_bounds.size - n_rows:]
        self.row_lower = np.full(limits.n_rows, -INFINITY)
        self.slack_groups = limits.group_names if soft else ()
        self._slack_of_row = limits.group if soft else np.full(n_rows, HARD_ROW)  # HARD_ROW: no slack
        # With the Joule model the lower limit's rows depend on the plan they are linearised
        # around: the controller writes them each tick (`write_rows`) and the solvers read A again.
        self.varying_rows = design.joule is not None
        self._aux_rows = limits.A_aux
        # The temperature floor's rows, which `floor_yielded` lifts (yielding.py); never an upper limit.
        floor_groups = [g for g, name in enumerate(self.slack_groups) if name.startswith(FLOOR_GROUP)]
        self._floor_rows = np.flatnonzero(np.isin(self._slack_of_row, floor_groups)) if floor_groups \
            else np.zeros(0, dtype=int)
        self.floor_yielded = False
        self.write_rows(0, limits.A, limits.b)
        self._row_constant = self.row_upper.copy()
        self._row_from_state = limits.E * self.row_scale[:, None]

    @property
    def has_floor(self) -> bool:
        """Whether a soft lower temperature limit is among the rows (one that may yield)."""
        return self._floor_rows.size > 0

    def write_rows(self, first: int, a_u: Matrix, b: Matrix) -> None:
        """Set the voltage part and bound of the thermal rows first .. first + len(b) - 1 to
        a_u u <= b (plus their slack), each row scaled to a unit norm so that a solver's primal
        tolerance means about the same in every row (a T row's entries are ~1e-4 K/V)."""
        rows = slice(first, first + len(b))
        self.A[rows, : self.horizon] = a_u
        self.A[rows, self.horizon:] = 0.0
        self.A[rows, self._aux] = self._aux_rows[rows]
        norms = np.linalg.norm(self.A[rows], axis=1)
        scale = self.row_scale[rows] = 1.0 / np.where(norms > 0, norms, 1.0)
        self.A[rows] *= scale[:, None]
        slack = self._slack_of_row[rows]
        relaxed = np.nonzero(slack != HARD_ROW)[0]
        self.A[rows.start + relaxed, self.horizon + slack[relaxed]] = -scale[relaxed] / self.slack_scale
        np.multiply(b, scale, out=self.row_upper[rows])
        if self.floor_yielded:
            self._lift_floor()

    def write_bounds(self, first: int, b: Matrix) -> None:
        """Set the bounds of the thermal rows first .. first + len(b) - 1 (rows as written)."""
        rows = slice(first, first + len(b))
        np.multiply(b, self.row_scale[rows], out=self.row_upper[rows])
        if self.floor_yielded:
            self._lift_floor()

    def _lift_floor(self) -> None:
        self.row_upper[self._floor_rows] = INFINITY

    def bound_first_voltage(self, low_v: float, high_v: float) -> None:
        """Bounds on u(k) alone for this tick, within the voltage limits (the Joule model's)."""
        self.lower_bounds[0], self.upper_bounds[0] = low_v, high_v
        self._check_bounds[0], self._check_bounds[self.horizon] = high_v, -low_v

    @property
    def n_variables(self) -> int:
        return self.horizon + self.n_slacks + self.n_aux

    def update(self, deformation_state: Matrix, thermal_state: Matrix) -> None:
        """Write q and the thermal rows' upper bounds for the states now (no allocation)."""
        self._state_to_q.dot(deformation_state, out=self.q[: self.horizon])
        self._row_from_state.dot(thermal_state, out=self.row_upper)
        self.row_upper += self._row_constant
        if self.floor_yielded:
            self._lift_floor()

    def satisfied_by(self, z: Matrix, tolerance: float) -> bool:
        """Whether `z` keeps the bounds and thermal rows, each to within `tolerance` relative to
        1 + the size of its bound (one tolerance then fits volts and the unit-norm rows alike).
        The usual case costs one product: every excess already within the absolute tolerance."""
        excess = self._check_values
        self._check_matrix.dot(z, out=excess)
        excess -= self._check_bounds
        if excess[excess.argmax()] <= tolerance:  # argmax: a NaN is the largest, and fails
            return True
        return bool(np.all(excess <= tolerance * (1.0 + np.abs(self._check_bounds))))

    def slacks(self, z: Matrix) -> Matrix:
        """The slacks s in K or W, one per entry of `slack_groups`."""
        return z[self.horizon: self.horizon + self.n_slacks] / self.slack_scale

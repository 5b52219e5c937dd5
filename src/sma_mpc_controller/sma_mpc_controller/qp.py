"""The QP of the paper's algorithm (Sect. 3.5), built once per design; each tick only vectors change.

Decision variables z = [u(k) .. u(k+np-1), kappa s_1 .. kappa s_g]: the np future voltages and one
slack per soft thermal limit (P upper, P lower, T upper, T lower: an L-infinity slack over the
horizon, in K or W), scaled by kappa.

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

from sma_beam_model.design import MpcDesign
from sma_beam_model.settings import check_ranges, setting
from sma_beam_model.statespace import Matrix

INFINITY = 1e30  # "no bound", as OSQP and DAQP both read it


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
        self.horizon = cost.horizon
        soft = limits.soft and limits.n_rows > 0
        self.n_slacks = len(limits.group_names) if soft else 0
        n = self.horizon + self.n_slacks
        self.objective_scale = float(np.max(np.diag(2 * cost.H)))

        self.P = np.zeros((n, n))
        self.P[: self.horizon, : self.horizon] = 2 * cost.H / self.objective_scale
        self.slack_scale = settings.slack_scale
        self.P[self.horizon:, self.horizon:] = (settings.slack_quadratic_weight / self.slack_scale**2
                                                * np.eye(self.n_slacks))
        self._state_to_q = 2 * cost.G / self.objective_scale
        self.q = np.zeros(n)
        self.q[self.horizon:] = settings.slack_linear_weight / self.slack_scale

        u_min, u_max = design.voltage_limits
        self.lower_bounds = np.concatenate([np.full(self.horizon, u_min), np.zeros(self.n_slacks)])
        self.upper_bounds = np.concatenate([np.full(self.horizon, u_max), np.full(self.n_slacks, INFINITY)])

        # Each thermal row scaled to a unit-norm voltage part, so that a solver's primal tolerance
        # means about the same in every row (a T row's entries are ~1e-4 K/V).
        norms = np.linalg.norm(limits.A, axis=1)
        self.row_scale = row_scale = 1.0 / np.where(norms > 0, norms, 1.0)
        self.A = np.zeros((limits.n_rows, n))
        self.A[:, : self.horizon] = limits.A * row_scale[:, None]
        if soft:
            self.A[np.arange(limits.n_rows), self.horizon + limits.group] = -row_scale / self.slack_scale
        self._row_constant = limits.b * row_scale
        self._row_from_state = limits.E * row_scale[:, None]

        # For checking an answer: every bound and row as one system G z <= h; the rows' part of h
        # is row_upper itself (a view), so `update` keeps it current.
        n_rows = limits.n_rows
        eye = np.eye(n)
        self._check_matrix = np.vstack([eye[: self.horizon], -eye, self.A])
        self._check_bounds = np.concatenate([self.upper_bounds[: self.horizon], -self.lower_bounds,
                                             self._row_constant])
        self._check_values = np.zeros(self._check_bounds.size)
        self.row_upper = self._check_bounds[self._check_bounds.size - n_rows:]
        self.row_lower = np.full(limits.n_rows, -INFINITY)
        self.slack_groups = limits.group_names if soft else ()

    @property
    def n_variables(self) -> int:
        return self.horizon + self.n_slacks

    def update(self, deformation_state: Matrix, thermal_state: Matrix) -> None:
        """Write q and the thermal rows' upper bounds for the states now (no allocation)."""
        np.matmul(self._state_to_q, deformation_state, out=self.q[: self.horizon])
        np.matmul(self._row_from_state, thermal_state, out=self.row_upper)
        self.row_upper += self._row_constant

    def satisfied_by(self, z: Matrix, tolerance: float) -> bool:
        """Whether `z` keeps the bounds and thermal rows, each to within `tolerance` relative to
        1 + the size of its bound (one tolerance then fits volts and the unit-norm rows alike).
        The usual case costs one product: every excess already within the absolute tolerance."""
        excess = self._check_values
        np.matmul(self._check_matrix, z, out=excess)
        excess -= self._check_bounds
        if excess.max() <= tolerance:
            return True
        return bool(np.all(excess <= tolerance * (1.0 + np.abs(self._check_bounds))))

    def slacks(self, z: Matrix) -> Matrix:
        """The slacks s in K or W, one per entry of `slack_groups`."""
        return z[self.horizon:] / self.slack_scale

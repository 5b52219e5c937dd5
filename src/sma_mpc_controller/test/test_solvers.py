"""Every back end against the stored reference solutions along closed-loop trajectories."""

import json
import sys
from pathlib import Path

import numpy as np
import pytest

from sma_beam_model.catalog import load_scenario
from sma_beam_model.design import mpc_design
from sma_beam_model.errors import ConfigError
from sma_mpc_controller.config import MpcConfig
from sma_mpc_controller.qp import MpcQp, QpSettings
from sma_mpc_controller.solvers import SOLVERS, SolverUnavailableError
from sma_mpc_controller.status import SolverStatus

STORED = json.loads((Path(__file__).parent / "data" / "stored_problems.json").read_text())
AGREEMENT_V = 1e-4


def qp_of(name: str, overrides=None) -> MpcQp:
    loaded = load_scenario(name, overrides)
    return MpcQp(mpc_design(loaded.scenario, loaded.models), QpSettings())


@pytest.mark.parametrize("scenario", sorted(STORED))
@pytest.mark.parametrize("solver", sorted(SOLVERS))
def test_back_end_agrees_with_stored_reference_solutions(solver, scenario):
    qp = qp_of(scenario)
    backend = SOLVERS[solver](qp)
    worst = 0.0
    for problem in STORED[scenario]:
        qp.update(np.array(problem["x_d"]), np.array(problem["x_t"]))
        result = backend.solve()
        assert result.status is SolverStatus.SOLVED, f"tick {problem['tick']}: {result.status.name}"
        worst = max(worst, float(np.max(np.abs(result.z[: qp.horizon] - problem["u"]))))
    assert worst <= AGREEMENT_V


@pytest.mark.parametrize("solver", sorted(SOLVERS))
def test_back_end_reports_an_infeasible_hard_limit_problem(solver):
    # Hard limits, wire at 40 degC: T >= 50 degC cannot be reached within 10 ticks.
    qp = qp_of("paper-simulation", {"controller.soft_state_limits": False})
    backend = SOLVERS[solver](qp)
    qp.update(np.array([0.0, 0.0]), np.array([0.8, 18.0]))
    assert backend.solve().status in (SolverStatus.INFEASIBLE, SolverStatus.MAX_ITERATIONS,
                                      SolverStatus.NUMERICAL_ERROR)
    if solver != "osqp":  # active-set methods certify infeasibility
        assert backend.solve().status is SolverStatus.INFEASIBLE


def test_unknown_solver_names_the_choices():
    loaded = load_scenario("paper-simulation")
    with pytest.raises(ConfigError, match="daqp, osqp, reference"):
        MpcConfig(loaded.scenario, loaded.models, solver="cplex")


def test_a_missing_optional_library_breaks_only_its_own_back_end(monkeypatch):
    monkeypatch.delitem(sys.modules, "sma_mpc_controller.solver_reference", raising=False)
    monkeypatch.setitem(sys.modules, "quadprog", None)  # import quadprog now fails
    qp = qp_of("paper-simulation")
    assert SOLVERS["daqp"](qp).solve().status is SolverStatus.SOLVED
    with pytest.raises(SolverUnavailableError, match=r"solver: this QP back end needs .*'quadprog'"):
        SOLVERS["reference"](qp)


def test_soft_limits_are_an_exact_penalty():
    # Wherever the hard-limit QP is feasible, the soft QP's slacks are zero and its plan is the same.
    soft, hard = qp_of("paper-simulation"), qp_of("paper-simulation", {"controller.soft_state_limits": False})
    soft_solver, hard_solver = SOLVERS["reference"](soft), SOLVERS["reference"](hard)
    feasible = 0
    for problem in STORED["paper-simulation"]:
        x_d, x_t = np.array(problem["x_d"]), np.array(problem["x_t"])
        hard.update(x_d, x_t)
        hard_result = hard_solver.solve()
        if hard_result.status is not SolverStatus.SOLVED:
            continue
        feasible += 1
        soft.update(x_d, x_t)
        z = soft_solver.solve().z
        assert np.max(soft.slacks(z)) <= 1e-9
        np.testing.assert_allclose(z[: soft.horizon], hard_result.z, atol=1e-6)
    assert feasible >= 100  # the check is not vacuous

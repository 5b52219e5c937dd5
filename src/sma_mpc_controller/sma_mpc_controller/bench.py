"""Closed-loop benchmark of the controller core: the figures `sma bench` prints.

For each scenario and back end: the whole closed loop (controller core + the scenario's plant),
timing every tick's solve and whole tick (estimate + QP vectors + solve + safety layer; the
predictions and slacks for the diagnostics come after the command and are not in it), and the
tick's work outside the solver; counting statuses. Then the same loop again, which being
deterministic poses the same QPs, solving each tick's QP with the reference too, to measure how
far the applied plan's first voltage is from the exact one. The timed loop runs without it: the
reference solve between ticks would evict the controller's data from the caches and add about
3 us to every tick.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass

from sma_beam_model.catalog import LoadedScenario
from sma_beam_model.plant import make_plant
from sma_common.timing import Timing

from .closed_loop import Trajectory, run_closed_loop
from .config import MpcConfig
from .controller import MpcController, TickResult
from .solver_reference import ReferenceSolver
from .status import SolverStatus


@dataclass(frozen=True)
class BenchResult:
    scenario: str
    solver: str
    ticks: int
    solve_time_us: Timing
    tick_time_us: Timing
    outside_solver_us: Timing  # tick minus solve, tick by tick
    status_counts: dict[str, int]
    fallback_ticks: int
    max_deviation_from_reference_v: float  # |u(k) - u_ref(k)| over ticks where both solved
    deadline_misses: int


def bench(loaded: LoadedScenario, solver: str, ticks: int | None = None) -> BenchResult:
    ticks = loaded.scenario.ticks if ticks is None else ticks
    controller = _controller(loaded, solver)
    timed = _closed_loop(loaded, controller, ticks)
    solved = [t for t in timed.ticks if t.status is SolverStatus.SOLVED]
    return BenchResult(
        loaded.scenario.name, solver, ticks, Timing.of_seconds([t.solve_time_s for t in solved]),
        Timing.of_seconds([t.tick_time_s for t in solved]),
        Timing.of_seconds([t.tick_time_s - t.solve_time_s for t in solved]),
        dict(Counter(t.status.name for t in timed.ticks)), sum(t.fallback_active for t in timed.ticks),
        _deviation_from_reference(loaded, solver, ticks), controller.deadline_misses)


def _controller(loaded: LoadedScenario, solver: str) -> MpcController:
    return MpcController(MpcConfig(loaded.scenario, loaded.models, solver=solver))


def _closed_loop(loaded: LoadedScenario, controller: MpcController, ticks: int,
                 on_tick: Callable[[TickResult], None] | None = None) -> Trajectory:
    return run_closed_loop(controller, make_plant(loaded.scenario, loaded.models), ticks, on_tick)


def _deviation_from_reference(loaded: LoadedScenario, solver: str, ticks: int) -> float:
    controller = _controller(loaded, solver)
    reference = ReferenceSolver(controller.qp)
    deviations: list[float] = []

    def compare_with_reference(result: TickResult) -> None:
        if result.status is SolverStatus.SOLVED:
            exact = reference.solve()  # the QP of this tick, still in controller.qp
            if exact.status is SolverStatus.SOLVED:
                deviations.append(abs(result.planned_voltage - float(exact.z[0])))

    _closed_loop(loaded, controller, ticks, compare_with_reference)
    return max(deviations, default=float("nan"))


def as_table(results: list[BenchResult]) -> str:
    header = (f"{'scenario':18} {'solver':10} {'ticks':>6} | {'solve med':>9} {'p99':>7} {'max':>7} | "
              f"{'tick med':>8} {'p99':>7} {'max':>7} | {'outside med':>11} {'p99':>7} | {'max |du| [V]':>12} | "
              f"statuses")
    lines = [header, "-" * len(header)]
    for r in results:
        statuses = ", ".join(f"{name} {count}" for name, count in sorted(r.status_counts.items()))
        lines.append(f"{r.scenario:18} {r.solver:10} {r.ticks:>6} | {r.solve_time_us.median:>9.1f} "
                     f"{r.solve_time_us.p99:>7.1f} {r.solve_time_us.max:>7.0f} | {r.tick_time_us.median:>8.1f} "
                     f"{r.tick_time_us.p99:>7.1f} {r.tick_time_us.max:>7.0f} | {r.outside_solver_us.median:>11.1f} "
                     f"{r.outside_solver_us.p99:>7.1f} | {r.max_deviation_from_reference_v:>12.2e} | {statuses}")
    lines.append("times in microseconds; tick = estimate + QP vectors + solve + safety layer; outside = tick - solve")
    return "\n".join(lines)

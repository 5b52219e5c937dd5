"""The controller core: one `step()` per tick, from readings to a safe voltage. No ROS here.

A tick: estimate both states (time update with the voltage applied over the last period,
measurement update with what is new), check the inputs, update the QP's vectors, solve, and pass
the answer through the safety layer.
"""

from __future__ import annotations

import time
from typing import NamedTuple

import numpy as np

from sma_beam_model.design import mpc_design
from sma_beam_model.statespace import Matrix
from sma_beam_model.thermal import POWER, TEMPERATURE, above_ambient_k

from .config import MpcConfig
from .estimator import DeformationEstimator, ThermalEstimator
from .qp import MpcQp
from .safety import Reading, SafetyAction, SafetyLayer, all_finite
from .solver import QpSolver, SolverFactory
from .solvers import SOLVERS
from .status import SolverStatus


class Prediction(NamedTuple):
    """The plan's predicted outputs at k+1 .. k+np."""

    deflection_m: Matrix
    temperature_c: Matrix
    power_w: Matrix


class TickResult(NamedTuple):
    """What one tick decided, as published on voltage_command and mpc_diagnostics."""

    voltage: float  # published [V]
    planned_voltage: float  # the solver's u(k) before the safety layer [V]; NaN if none
    safety_action: SafetyAction
    status: SolverStatus
    iterations: int
    solve_time_s: float
    tick_time_s: float
    objective: float  # the QP's, normalised; NaN if not solved
    slack_temperature_k: float
    slack_power_w: float
    deadline_misses: int
    plan: Matrix | None  # u(k) .. u(k+np-1) [V]; None if not solved
    states: Matrix | None  # [x_d; x_t] the plan was made from; None if not solved

    @property
    def fallback_active(self) -> bool:
        return self.safety_action not in (SafetyAction.NONE, SafetyAction.CLAMPED)


class MpcController:
    """The thermally constrained MPC of Sect. 3.5 with estimation and the safety layer."""

    _deformation: DeformationEstimator
    _thermal: ThermalEstimator

    def __init__(self, config: MpcConfig, solver_factory: SolverFactory | None = None) -> None:
        self._solver_factory = solver_factory
        self._build(config)
        self.reset()

    def _build(self, config: MpcConfig) -> None:
        self.config = config
        scenario = config.scenario
        self.sample_time_s = scenario.sample_time_s
        self._ambient_c = scenario.ambient_temperature_c
        self.design = mpc_design(scenario, config.models)
        self.qp = MpcQp(self.design, config.qp)
        self.solver: QpSolver = (self._solver_factory or SOLVERS[config.solver])(self.qp)
        self.safety = SafetyLayer(config.safety_limits())
        self._build_predictor()
        groups = self.qp.slack_groups
        self._temperature_slacks = [i for i, g in enumerate(groups) if g.startswith("T")]
        self._power_slacks = [i for i, g in enumerate(groups) if g.startswith("P")]

    def reconfigure(self, config: MpcConfig) -> None:
        """New weights, limits, solver or tuning while running: the QP is rebuilt, the estimates and an
        over-temperature latch carry over (models, Ts and ambient must not change)."""
        old = self.config.scenario
        if (config.models, config.scenario.sample_time_s, config.scenario.ambient_temperature_c) != (
                self.config.models, old.sample_time_s, old.ambient_temperature_c):
            raise ValueError("the models, sample time and ambient temperature cannot change while running")
        states = (self._deformation.state, self._thermal.state)
        over_temperature = self.safety.over_temperature
        self._build(config)
        self._deformation = DeformationEstimator(self.design.deformation, config.estimator)
        self._thermal = ThermalEstimator(self.design.thermal)
        self._deformation.state, self._thermal.state = states
        self.safety.over_temperature = over_temperature

    def _build_predictor(self) -> None:
        """One matrix from [x_d; x_t; u] to [deflection; temperature; power] over the horizon."""
        horizon = self.qp.horizon
        m_d, n_d = self.design.deformation_prediction
        m_t, n_t = self.design.thermal_prediction
        predictor = np.zeros((3 * horizon, 4 + horizon))
        rows = (slice(0, horizon), slice(horizon, 2 * horizon), slice(2 * horizon, 3 * horizon))
        predictor[rows[0], 0:2], predictor[rows[0], 4:] = m_d[0::2], n_d[0::2]
        predictor[rows[1], 2:4], predictor[rows[1], 4:] = m_t[TEMPERATURE::2], n_t[TEMPERATURE::2]
        predictor[rows[2], 2:4], predictor[rows[2], 4:] = m_t[POWER::2], n_t[POWER::2]
        self._predictor = predictor
        self._prediction_offset = np.zeros(3 * horizon)
        self._prediction_offset[rows[1]] = self._ambient_c  # temperature above ambient -> degC

    def reset(self) -> None:
        """Forget all state: estimates, the last plan, counters (on activation)."""
        self._deformation = DeformationEstimator(self.design.deformation, self.config.estimator)
        self._thermal = ThermalEstimator(self.design.thermal)
        self.safety.reset()
        self._applied_voltage = 0.0
        self._last_stamps: list[float | None] = [None, None, None]
        self.deadline_misses = 0

    @property
    def estimates(self) -> tuple[Matrix | None, Matrix | None]:
        """The deformation state [m, m/s] and thermal state [W, K above ambient] of the last tick."""
        return self._deformation.state, self._thermal.state

    def step(self, now_s: float, deflection: Reading | None, temperature: Reading | None = None,
             power: Reading | None = None) -> TickResult:
        """One tick at `now_s` with the latest reading of each sensor (None: never received)."""
        start = time.perf_counter()
        fresh = self._fresh((deflection, temperature, power))
        blocked = self.safety.check_inputs(now_s, deflection, temperature, power)
        if blocked in (SafetyAction.ZERO_NON_FINITE, SafetyAction.ZERO_STALE_DATA):
            # Estimates built on such data cannot be trusted: start again from the next readings.
            self._deformation.state = self._thermal.state = None
            return self._unsolved(start, blocked)
        x_d, x_t = self._estimate(fresh, temperature, power)
        if blocked is not None:
            return self._unsolved(start, blocked)
        if x_d is None or x_t is None:
            return self._unsolved(start, SafetyAction.ZERO_STALE_DATA)

        self.qp.update(x_d, x_t)
        solve_start = time.perf_counter()
        result = self.solver.solve()
        solve_time = time.perf_counter() - solve_start
        z, status = result.z, result.status
        if status is SolverStatus.SOLVED and not all_finite(z):
            status = SolverStatus.NUMERICAL_ERROR
        horizon = self.qp.horizon
        plan = z[:horizon]
        voltage, action = self.safety.command(status, plan)
        self._applied_voltage = voltage
        if status is not SolverStatus.SOLVED:
            return self._result(start, voltage, action, status, result.iterations, solve_time)

        slacks = self.qp.slacks(z).tolist()
        slack_t = max([slacks[i] for i in self._temperature_slacks], default=0.0)
        slack_p = max([slacks[i] for i in self._power_slacks], default=0.0)
        states = np.concatenate([x_d, x_t, plan])
        return self._result(start, voltage, action, status, result.iterations, solve_time, float(plan[0]),
                            result.objective, slack_t, slack_p, states)

    def predict(self, result: TickResult) -> Prediction | None:
        """The plan's predicted deflection, temperature and power (for the diagnostics, after the
        command has gone out: not part of the tick)."""
        if result.states is None:
            return None
        horizon = self.qp.horizon
        predicted = self._predictor @ result.states + self._prediction_offset
        return Prediction(predicted[:horizon], predicted[horizon:2 * horizon], predicted[2 * horizon:])

    def _estimate(self, fresh: list[float | None], temperature: Reading | None,
                  power: Reading | None) -> tuple[Matrix | None, Matrix | None]:
        x_d = self._deformation.update(self._applied_voltage, fresh[0])
        t_rel = None if fresh[1] is None else above_ambient_k(fresh[1], self._ambient_c)
        x_t = self._thermal.update(self._applied_voltage, fresh[2], t_rel)
        if x_t is None and not self.design.thermal_limits.n_rows:
            # Without thermal limits the thermal state only feeds the diagnostics.
            t = 0.0 if temperature is None else above_ambient_k(temperature.value, self._ambient_c)
            x_t = np.array([0.0 if power is None else power.value, t])
        return x_d, x_t

    def _fresh(self, readings: tuple[Reading | None, ...]) -> list[float | None]:
        """Each reading's value if it is newer than the one used last tick, else None."""
        values: list[float | None] = []
        for index, reading in enumerate(readings):
            last = self._last_stamps[index]
            if reading is not None and (last is None or reading.stamp_s > last):
                self._last_stamps[index] = reading.stamp_s
                values.append(reading.value)
            else:
                values.append(None)
        return values

    def _unsolved(self, start: float, action: SafetyAction) -> TickResult:
        """A tick on which the safety layer forced 0 V before any solve."""
        self._applied_voltage = 0.0
        return self._result(start, 0.0, action, SolverStatus.NOT_SOLVED, 0, 0.0)

    def _result(self, start: float, voltage: float, action: SafetyAction, status: SolverStatus,
                iterations: int, solve_time: float, planned: float = float("nan"),
                objective: float = float("nan"), slack_t: float = 0.0, slack_p: float = 0.0,
                states: Matrix | None = None) -> TickResult:
        tick_time = time.perf_counter() - start
        if tick_time > self.sample_time_s:
            self.deadline_misses += 1
        plan = None if states is None else states[4:]
        return TickResult(voltage, planned, action, status, iterations, solve_time, tick_time, objective,
                          slack_t, slack_p, self.deadline_misses, plan, states)

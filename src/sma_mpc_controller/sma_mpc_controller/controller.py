"""The controller core: one `step()` per tick, from readings to a safe voltage. No ROS here.

A tick: estimate both states (time update with the voltage applied over the last period,
measurement update with what is new), check the inputs, update the QP's vectors, solve, and pass
the answer through the safety layer.
"""

from __future__ import annotations

import math
import time
from typing import NamedTuple

import numpy as np

from sma_beam_model.design import mpc_design
from sma_beam_model.errors import ConfigError
from sma_beam_model.statespace import Matrix
from sma_beam_model.thermal import POWER, TEMPERATURE, above_ambient_k

from .adaptation import AdaptationEstimate, AdaptiveWireEstimator
from .config import MpcConfig
from .estimator import DeformationEstimator, ThermalEstimator, WireTemperatureEstimator
from .joule_rows import JouleRows
from .measurements import Measurements
from .qp import FLOOR_GROUP, MpcQp
from .safety import SafetyAction, SafetyLayer, all_finite
from .solver import QpSolver, SolveResult, SolverFactory
from .solvers import SOLVERS
from .status import SolverStatus
from .yielding import FloorYield

SOLUTION_TOLERANCE = 1e-5  # relative excess over a bound or row beyond which "solved" is not believed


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
    deadline_misses: int
    solution: Matrix | None  # the QP's z = [plan; slacks; ...]; None if not solved
    # The states the plan was made from (None if not solved): two fields, not a tuple, so that a
    # tick leaves one object for the garbage collector to track (30,000 kept results cost it 24 ms).
    deformation_state: Matrix | None
    thermal_state: Matrix | None
    floor_yielded: bool = False  # the temperature floor was out of reach and lifted this tick (yielding.py)
    adaptation: AdaptationEstimate | None = None  # the Joule model's online adaptation, when on

    @property
    def fallback_active(self) -> bool:
        return self.safety_action not in (SafetyAction.NONE, SafetyAction.CLAMPED)


class Slacks(NamedTuple):
    """How far the plan relaxes the soft limits: the largest slack of each kind (0 if none)."""

    temperature_k: float
    power_w: float


class DesignError(ConfigError):
    """The settings are valid one by one but admit no controller (the design or the QP's setup
    failed): the user changes the settings, as for any ConfigError."""

    def __init__(self, cause: Exception) -> None:
        super().__init__("controller", f"cannot be designed for these settings: {' '.join(str(cause).split())}")


class _Solved(NamedTuple):
    """One solve: the solver's result, its iterations (the Joule rows' loop counts them all), its
    time [s] and the thermal adaptation's estimate it was made with (None when off)."""

    result: SolveResult
    iterations: int
    time_s: float
    adaptation: AdaptationEstimate | None


class MpcController:
    """The thermally constrained MPC of Sect. 3.5 with estimation and the safety layer."""

    _last_stamps: dict[str, float]  # per sensor, the stamp of the reading used last
    _applied_voltage: float
    deadline_misses: int

    def __init__(self, config: MpcConfig, solver_factory: SolverFactory | None = None) -> None:
        self._injected_factory = solver_factory
        self._solver_factory = solver_factory or SOLVERS[config.solver]
        self.config = config
        scenario = config.scenario
        self.sample_time_s = scenario.sample_time_s
        self._ambient_c = scenario.ambient_temperature_c
        try:
            self.design = mpc_design(scenario, config.models)
            self.qp = MpcQp(self.design, config.qp)
            self.solver: QpSolver = self._solver_factory(self.qp)
        except ConfigError:
            raise
        # What scipy (a Lyapunov or Riccati equation without a solution), numpy (a singular
        # matrix) and a solver's setup raise when the settings admit no controller.
        except (ValueError, ArithmeticError, RuntimeError) as error:
            raise DesignError(error) from error
        self.safety = SafetyLayer(config.safety_limits())
        self._build_predictor()
        groups = self.qp.slack_groups
        self._temperature_slacks = [i for i, g in enumerate(groups) if g.startswith("T")]
        self._floor_slacks = [i for i, g in enumerate(groups) if g.startswith(FLOOR_GROUP)]
        self._floor = FloorYield(self.sample_time_s) if self.qp.has_floor else None
        self._power_slacks = [i for i, g in enumerate(groups) if g.startswith("P")]
        self._deformation = DeformationEstimator(self.design.deformation, config.estimator,
                                                 scenario.controller.offset_free)
        joule = self.design.joule
        self._joule_rows = None if joule is None else JouleRows(self.qp, joule)
        self._thermal = self._thermal_estimator(config)
        self.reset()
        self._renew_solver = False  # the solver was just set up

    def _thermal_estimator(self, config: MpcConfig) -> ThermalEstimator | WireTemperatureEstimator \
            | AdaptiveWireEstimator:
        joule, estimator = self.design.joule, config.estimator
        if joule is None:
            return ThermalEstimator(self.design.thermal, estimator)
        if config.adaptation.thermal_adaptation:
            return AdaptiveWireEstimator(joule.wires, config.adaptation, estimator.temperature_noise_c,
                                         estimator.temperature_process_noise_k)
        return WireTemperatureEstimator(joule.wires, estimator)

    def reconfigured(self, config: MpcConfig) -> MpcController:
        """A complete controller for new weights, limits, solver or tuning, built without touching
        this one (a failure raises and changes nothing); `continue_from` then hands it the running
        state. The models, Ts and ambient cannot change while running."""
        old = self.config.scenario
        if (config.models, config.scenario.sample_time_s, config.scenario.ambient_temperature_c) != (
                self.config.models, old.sample_time_s, old.ambient_temperature_c):
            raise ConfigError("model_file", "the models, sample time and ambient temperature cannot change "
                              "while running")
        return MpcController(config, self._injected_factory)

    def continue_from(self, previous: MpcController) -> None:
        """Carry on from `previous`: its estimates, over-temperature latch, sources, counters and stamps."""
        self._deformation.state, self._thermal.state = previous.estimates
        self._deformation.offset_m = previous._deformation.offset_m
        if isinstance(self._thermal, WireTemperatureEstimator) and isinstance(previous._thermal,
                                                                             WireTemperatureEstimator):
            self._thermal.covariance = previous._thermal.covariance  # the belief with its mean
        if isinstance(self._thermal, AdaptiveWireEstimator) and isinstance(previous._thermal, AdaptiveWireEstimator):
            self._thermal.mean, self._thermal.covariance = previous._thermal.mean, previous._thermal.covariance
        if self._floor is not None and previous._floor is not None:
            self._floor, self.qp.floor_yielded = previous._floor, previous.qp.floor_yielded
        self.safety.over_temperature = previous.safety.over_temperature
        self.safety.several_sources = previous.safety.several_sources
        self.safety.counters = previous.safety.counters
        self._last_stamps = dict(previous._last_stamps)
        self._applied_voltage = previous._applied_voltage
        self.deadline_misses = previous.deadline_misses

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
        self._deformation.state = self._thermal.state = None
        if isinstance(self._thermal, AdaptiveWireEstimator):
            self._thermal.forget()
        self.safety.reset()
        self._applied_voltage = 0.0
        self._last_stamps = {}
        self.deadline_misses = 0
        self._renew_solver = True  # activation starts from a clean solver, without a warm start
        if self._joule_rows is not None:
            self._joule_rows.forget()
        if self._floor is not None:
            self._floor.reset()
        self.qp.floor_yielded = False

    @property
    def estimates(self) -> tuple[Matrix | None, Matrix | None]:
        """The deformation state [m, m/s] and thermal state [W, K above ambient] of the last tick."""
        return self._deformation.state, self._thermal.state

    def step(self, now_s: float, measurements: Measurements) -> TickResult:
        """One tick at `now_s` with the latest reading of each sensor."""
        start = time.perf_counter()
        states = self._checked_estimates(now_s, measurements)
        if isinstance(states, SafetyAction):
            return self._unsolved(start, states)
        solved = self._solve(*states)
        status = solved.result.status
        if status is SolverStatus.SOLVED:
            status = self._believed(solved.result.z)
        plan = solved.result.z[: self.qp.horizon]
        voltage, action = self.safety.command(status, plan)
        self._applied_voltage = voltage
        if status is not SolverStatus.SOLVED:
            self._forget_after_failure(action)
            return self._result(start, voltage, action, status, solved)
        if self._joule_rows is not None:
            self._joule_rows.remember(plan)
        yielded = self.qp.floor_yielded
        if self._floor is not None:
            slacks = self.qp.slacks(solved.result.z)
            self.qp.floor_yielded = self._floor.observe(max(slacks[i] for i in self._floor_slacks))
        return self._result(start, voltage, action, status, solved, states, yielded)

    def _checked_estimates(self, now_s: float, measurements: Measurements) -> tuple[Matrix, Matrix] | SafetyAction:
        """Both states, estimated from the readings the safety layer lets in; or the action that
        gives 0 V this tick."""
        blocked = self.safety.check_inputs(now_s, measurements)
        if blocked is not None:
            self._renew_solver = True  # no warm start from before an anomaly
        if blocked is SafetyAction.ZERO_STALE_DATA:
            # Estimates built on such data cannot be trusted: start again from the next readings.
            self._deformation.state = self._thermal.state = None
            return blocked
        if blocked is not None and blocked.rejects_readings:
            self._estimate(Measurements())  # the time update only: the readings never get in
            return blocked
        x_d, x_t = self._estimate(measurements)
        if blocked is not None:
            return blocked
        if x_d is None or x_t is None:
            return self.safety.zero(SafetyAction.ZERO_STALE_DATA)
        return x_d, x_t

    def _solve(self, x_d: Matrix, x_t: Matrix) -> _Solved:
        self.qp.update(x_d, x_t)
        if self._renew_solver:
            self.solver, self._renew_solver = self._solver_factory(self.qp), False
        adaptive = self._thermal if isinstance(self._thermal, AdaptiveWireEstimator) else None
        belief = None if adaptive is None else adaptive.belief(self.qp.horizon)
        solve_start = time.perf_counter()
        if self._joule_rows is None:
            result = self.solver.solve()
            iterations = result.iterations
        else:
            result, iterations = self._joule_rows.solve(self.solver, x_t, belief)
        return _Solved(result, iterations, time.perf_counter() - solve_start,
                       None if adaptive is None or belief is None else adaptive.estimate(belief))

    def _forget_after_failure(self, action: SafetyAction) -> None:
        self._renew_solver = True  # a failed solve may leave the warm start corrupted
        if self._joule_rows is not None:
            self._joule_rows.forget()
        if action is SafetyAction.ZERO_SOLVER_FAILURE:
            # Failures beyond the shifted plan: perhaps the estimate itself; start it again.
            self._deformation.state = self._thermal.state = None

    def _believed(self, z: Matrix) -> SolverStatus:
        """SOLVED for an answer that is finite and keeps the QP's bounds and rows, else why not."""
        if not all_finite(z):
            return SolverStatus.NUMERICAL_ERROR
        if not self.qp.satisfied_by(z, SOLUTION_TOLERANCE):
            return SolverStatus.INVALID_SOLUTION
        return SolverStatus.SOLVED

    # -- the diagnostics, after the command has gone out: not part of the tick --------------------
    def predict(self, result: TickResult) -> Prediction | None:
        """The plan's predicted deflection, temperature and power."""
        x_d, x_t = result.deformation_state, result.thermal_state
        if result.solution is None or x_d is None or x_t is None:
            return None
        horizon = self.qp.horizon
        plan = result.solution[:horizon]
        predicted = self._predictor @ np.concatenate([x_d, x_t, plan]) + self._prediction_offset
        joule = self.design.joule
        if joule is None:
            return Prediction(predicted[:horizon], predicted[horizon:2 * horizon], predicted[2 * horizon:])
        # The hotter wire (what the sensor reads), and the electrical power of the step before each.
        belief = None if result.adaptation is None else result.adaptation.predicting(joule.wires)
        hotter = joule.predict_k(x_t, plan, belief).max(axis=0) + self._ambient_c
        return Prediction(predicted[:horizon], hotter, joule.wires.heating_w(plan).sum(axis=0))

    def slacks(self, result: TickResult) -> Slacks:
        """The plan's largest temperature and power slacks (zero for a tick without a plan)."""
        if result.solution is None:
            return Slacks(0.0, 0.0)
        slacks = self.qp.slacks(result.solution).tolist()
        return Slacks(max([slacks[i] for i in self._temperature_slacks], default=0.0),
                      max([slacks[i] for i in self._power_slacks], default=0.0))

    def _estimate(self, measurements: Measurements) -> tuple[Matrix | None, Matrix | None]:
        fresh = self._fresh(measurements)
        x_d = self._deformation.update(self._applied_voltage, fresh.get("deflection"))
        temperature = fresh.get("temperature")
        t_rel = None if temperature is None else above_ambient_k(temperature, self._ambient_c)
        x_t = self._thermal.update(self._applied_voltage, fresh.get("power"), t_rel)
        if x_t is None and not self.design.thermal_limits.n_rows:
            # Without thermal limits the thermal state only feeds the diagnostics.
            t, p = measurements.temperature, measurements.power
            x_t = np.array([0.0 if p is None else p.value,
                            0.0 if t is None else above_ambient_k(t.value, self._ambient_c)])
        return x_d, x_t

    def _fresh(self, measurements: Measurements) -> dict[str, float]:
        """The value of each reading newer than the one that sensor gave last tick."""
        values: dict[str, float] = {}
        for name, reading in measurements.items():
            if reading is not None and reading.stamp_s > self._last_stamps.get(name, -math.inf):
                self._last_stamps[name] = reading.stamp_s
                values[name] = reading.value
        return values

    def _unsolved(self, start: float, action: SafetyAction) -> TickResult:
        """A tick on which the safety layer forced 0 V before any solve."""
        self._applied_voltage = 0.0
        return self._result(start, 0.0, action, SolverStatus.NOT_SOLVED)

    def _result(self, start: float, voltage: float, action: SafetyAction, status: SolverStatus,
                solved: _Solved | None = None, states: tuple[Matrix, Matrix] | None = None,
                floor_yielded: bool = False) -> TickResult:
        """The tick's result; `states` (x_d, x_t) only when its plan is applied."""
        tick_time = time.perf_counter() - start
        if tick_time > self.sample_time_s:
            self.deadline_misses += 1
        iterations, solve_time = (0, 0.0) if solved is None else (solved.iterations, solved.time_s)
        if solved is None or states is None:
            return TickResult(voltage, math.nan, action, status, iterations, solve_time, tick_time, math.nan,
                              self.deadline_misses, None, None, None)
        z = solved.result.z
        return TickResult(voltage, float(z[0]), action, status, iterations, solve_time, tick_time,
                          solved.result.objective, self.deadline_misses, z, *states, floor_yielded, solved.adaptation)

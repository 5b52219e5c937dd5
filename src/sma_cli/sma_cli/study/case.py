"""One case of a study: the scenario with its settings, run as `sma run` runs it in lockstep but
without the graph (the controller core against the plant, `run_closed_loop`), and its figures.

A case that fails is a row with its error, not a lost study.
"""

from __future__ import annotations

import math
import time
import traceback
from collections.abc import Mapping

import numpy as np

from sma_beam_model.catalog import LoadedScenario, load_scenario
from sma_beam_model.joule import WIRE_NAMES
from sma_beam_model.plant import make_plant
from sma_beam_model.run_figures import excess_integral, iae, settling_time_5pct_s
from sma_beam_model.scenario import PlantKind
from sma_beam_model.statespace import Matrix
from sma_mpc_controller.closed_loop import Trajectory, run_closed_loop
from sma_mpc_controller.config import MpcConfig
from sma_mpc_controller.controller import MpcController
from sma_mpc_controller.safety import SafetyAction

FINAL_S = 5.0  # the mean voltage of the run's last seconds: the DC a held offset or force costs the wires
WIRE_COLUMNS = tuple(f"{wire}_wire_{end}_c" for wire in WIRE_NAMES for end in ("min", "max"))


def run_case(scenario: str, overrides: Mapping[str, object]) -> dict[str, object]:
    """The case's figures (`spec.METRICS`, each wire's range, the run's wall time), or its error."""
    start = time.perf_counter()
    try:
        loaded = load_scenario(scenario, dict(overrides))
        closed, wires_c = closed_loop(loaded)
        row = figures(loaded, closed, wires_c)
    except Exception as error:  # noqa: BLE001 - any failure of a case is that case's row
        return {"error": f"{type(error).__name__}: {' '.join(str(error).split())}",
                "traceback": traceback.format_exc(limit=3), "wall_s": time.perf_counter() - start}
    return {**row, "error": "", "wall_s": time.perf_counter() - start}


def closed_loop(loaded: LoadedScenario) -> tuple[Trajectory, Matrix]:
    """The lockstep closed loop, and both wires' true temperatures per tick [degC, (ticks, 2)]."""
    scenario = loaded.scenario
    plant = make_plant(scenario, loaded.models)
    wires: list[Matrix] = []
    closed = run_closed_loop(MpcController(MpcConfig(scenario, loaded.models)), plant, scenario.ticks,
                             lambda _: wires.append(plant.wire_temperatures_c))
    return closed, np.array(wires)


def figures(loaded: LoadedScenario, closed: Trajectory, wires_c: Matrix) -> dict[str, object]:
    scenario = loaded.scenario
    ts, c = scenario.sample_time_s, scenario.controller
    offset = scenario.plant.disturbance.sensor_offset_m  # the settling of the beam, not of its reading
    deflection = closed.deflection_m - offset
    solved = [tick.solve_time_s for tick in closed.ticks if tick.solution is not None]
    one_wire = scenario.plant.kind is not PlantKind.PHYSICAL  # eq. 5's one temperature
    violation = sum(excess_integral(wires_c[:, i], c.temperature_max_c, True, ts)
                    + excess_integral(wires_c[:, i], c.temperature_min_c, False, ts)
                    for i in range(1 if one_wire else 2))
    ranges = {column: float(getattr(wires_c[:, i // 2], "min" if i % 2 == 0 else "max")())
              for i, column in enumerate(WIRE_COLUMNS)}
    return {"settling_s": settling_time_5pct_s(closed.time_s, deflection),
            "iae_ratio": iae(deflection, ts) / _open_loop_iae(loaded),
            "max_abs_voltage_v": float(np.max(np.abs(closed.voltage_v))),
            "final_mean_voltage_v": float(np.mean(closed.voltage_v[closed.time_s >= closed.time_s[-1] - FINAL_S])),
            "band_violation_k_s": violation,
            "over_temperature_ticks": sum(t.safety_action is SafetyAction.ZERO_OVER_TEMPERATURE for t in closed.ticks),
            "fallback_ticks": sum(t.fallback_active for t in closed.ticks),
            "solve_p99_us": float(np.percentile(solved, 99)) * 1e6 if solved else math.nan,
            **ranges}


def _open_loop_iae(loaded: LoadedScenario) -> float:
    """The IAE of the same plant left alone (u = 0), its disturbances included."""
    scenario = loaded.scenario
    plant = make_plant(scenario, loaded.models)
    deflections = []
    for _ in range(scenario.ticks):
        deflections.append(plant.measure().deflection_m - scenario.plant.disturbance.sensor_offset_m)
        plant.advance(0.0, scenario.sample_time_s)
    return iae(np.array(deflections), scenario.sample_time_s)

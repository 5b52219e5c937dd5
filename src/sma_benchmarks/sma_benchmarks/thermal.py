"""`sma bench-thermal`: how well the MPC holds the wires' band when the plant is not its model.

A Joule scenario (physical-simulation by default) in lockstep, the controller core against the
simulated plant as `sma run` has them without the graph, once per case of `plant.mismatch`: each
wire's resistance, heat capacity or cooling, the ambient, one at a time and the four worst
together. The MPC keeps the scenario's model, adapting it online unless `adaptation` is off.
Per case: the settling time (5 %), the IAE against the open loop, each wire's range, the band
violation (the integral of both wires' excess over the band, K s) and whether the guard's cutoff was reached.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

from sma_beam_model.catalog import LoadedScenario, load_scenario
from sma_beam_model.plant import PhysicalPlant
from sma_beam_model.run_figures import excess_integral, iae, settling_time_5pct_s
from sma_beam_model.scenario import PlantKind, ThermalKind
from sma_beam_model.wire_guard import WireGuardLimits
from sma_mpc_controller.adaptation import AdaptationSettings
from sma_mpc_controller.closed_loop import run_closed_loop
from sma_mpc_controller.config import MpcConfig
from sma_mpc_controller.controller import MpcController


def _wires(name: str, value: float) -> dict[str, object]:
    return {f"plant.mismatch.{wire}_wire.{name}": value for wire in ("positive", "negative")}


# The cases: both wires off by the same relative error, or the ambient by an offset.
CASES: dict[str, dict[str, object]] = {
    "exact": {},
    "R -20 %": _wires("resistance", -0.2),
    "R +20 %": _wires("resistance", 0.2),
    "cooling -30 %": _wires("cooling", -0.3),
    "cooling +30 %": _wires("cooling", 0.3),
    "heat capacity -20 %": _wires("heat_capacity", -0.2),
    "heat capacity +20 %": _wires("heat_capacity", 0.2),
    "ambient +5 K": {"plant.mismatch.ambient_k": 5.0},
    "ambient -5 K": {"plant.mismatch.ambient_k": -5.0},
    "worst four": {**_wires("resistance", -0.2), **_wires("cooling", -0.3), **_wires("heat_capacity", -0.2),
                   "plant.mismatch.ambient_k": 5.0},
}


@dataclass(frozen=True)
class CaseResult:
    case: str
    settling_s: float
    iae_ratio: float
    wires_c: tuple[tuple[float, float], tuple[float, float]]  # (min, max) of the positive, negative wire
    band_violation_k_s: float
    cutoff_reached: bool


def bench_thermal(scenario: str = "physical-simulation", overrides: Mapping[str, object] | None = None,
                  cases: Mapping[str, Mapping[str, object]] = CASES,
                  progress: Callable[[str], None] = lambda _: None, adaptation: bool = True) -> list[CaseResult]:
    base = dict(overrides or {})
    loaded = load_scenario(scenario, base)
    if loaded.scenario.plant.kind is not PlantKind.PHYSICAL or loaded.scenario.thermal.kind is not ThermalKind.JOULE:
        raise ValueError(f"{scenario}: bench-thermal needs a Joule scenario (plant.kind physical, thermal.kind joule)")
    open_loop = _open_loop_iae(loaded)
    results = []
    for name, case in cases.items():
        progress(name)
        results.append(_case(name, load_scenario(scenario, {**base, **case}), open_loop, adaptation))
    return results


def _open_loop_iae(loaded: LoadedScenario) -> float:
    scenario = loaded.scenario
    plant = PhysicalPlant(scenario, loaded.models)
    deflections = []
    for _ in range(scenario.ticks):
        deflections.append(plant.measure().deflection_m)
        plant.advance(0.0, scenario.sample_time_s)
    return iae(np.array(deflections), scenario.sample_time_s)


def _case(name: str, loaded: LoadedScenario, open_loop_iae: float, adaptation: bool) -> CaseResult:
    scenario = loaded.scenario
    plant = PhysicalPlant(scenario, loaded.models)
    wires_k = []
    config = MpcConfig(scenario, loaded.models, adaptation=AdaptationSettings(thermal_adaptation=adaptation))
    closed = run_closed_loop(MpcController(config), plant, scenario.ticks,
                             lambda _: wires_k.append(plant.wire_temperatures_k.copy()))
    wires_c = np.array(wires_k) + scenario.ambient_temperature_c + scenario.plant.mismatch.ambient_k
    c, ts = scenario.controller, scenario.sample_time_s
    violation = sum(excess_integral(wires_c[:, i], c.temperature_max_c, True, ts)
                    + excess_integral(wires_c[:, i], c.temperature_min_c, False, ts) for i in range(2))
    positive, negative = ((float(wires_c[:, i].min()), float(wires_c[:, i].max())) for i in range(2))
    return CaseResult(name, settling_time_5pct_s(closed.time_s, closed.deflection_m),
                      iae(closed.deflection_m, ts) / open_loop_iae, (positive, negative),
                      violation, bool(wires_c.max() >= WireGuardLimits().cutoff_c))


def as_table(results: list[CaseResult]) -> str:
    exact = next((r.settling_s for r in results if r.case == "exact"), None)
    lines = ["| plant differs by | settling [s] | vs exact | IAE ratio | positive wire [degC] | negative wire [degC] "
             "| band violation [K s] | cutoff |", "|---|---|---|---|---|---|---|---|"]
    for r in results:
        against = "" if exact is None or not exact else f"{r.settling_s / exact - 1:+.1%}"
        (p_low, p_high), (n_low, n_high) = r.wires_c
        cutoff = "reached" if r.cutoff_reached else "-"
        lines.append(f"| {r.case} | {r.settling_s:.2f} | {against} | {r.iae_ratio:.3f} | {p_low:.2f}-{p_high:.2f} | "
                     f"{n_low:.2f}-{n_high:.2f} | {r.band_violation_k_s:.3f} | {cutoff} |")
    return "\n".join(lines)

"""Writes stored_joule_problems.json: the Joule model's QPs along a closed loop on the physical
plant, and states at and past the band's edges that a run seldom visits.

Run from this directory after a change of the Joule formulation, and commit the result:
    python make_stored_joule_problems.py
Each problem is what one tick's rows are built from: the deformation state, both wires'
temperatures above ambient and the last tick's plan (the tangents start from it, shifted). The
tests judge the answers against the exact (nonlinear) limits, not against stored answers.
"""

import itertools
import json
from pathlib import Path

import numpy as np

from sma_beam_model.catalog import load_scenario
from sma_beam_model.plant import PhysicalPlant
from sma_mpc_controller.closed_loop import run_closed_loop
from sma_mpc_controller.config import MpcConfig
from sma_mpc_controller.controller import MpcController, TickResult

SCENARIO = "physical-simulation"
NOISE_FREE = {"plant.deflection_noise_m": 0.0, "plant.temperature_noise_c": 0.0, "plant.power_noise_w": 0.0}
EVERY = 30  # 100 problems from the run
AMBIENT_C = 22.0
# (deflection [m], velocity [m/s], wire temperatures [degC]) at the edges of the band 50..55 degC.
EDGES = [(0.005, 0.0, (55.0, 55.0)), (0.003, 0.1, (55.3, 54.0)), (0.003, -0.1, (54.0, 55.3)),
         (1e-5, 0.0, (50.0, 50.0)), (1e-5, 0.0, (49.7, 52.0)), (0.002, 0.05, (50.01, 54.99)),
         (0.004, 0.2, (56.0, 56.0)), (1e-5, 0.0, (49.0, 49.0))]


def problems() -> list[dict[str, object]]:
    loaded = load_scenario(SCENARIO, NOISE_FREE)
    scenario = loaded.scenario
    controller = MpcController(MpcConfig(scenario, loaded.models))
    stored: list[dict[str, object]] = []
    ticks = itertools.count()
    last_plan = np.zeros(scenario.controller.horizon)

    def store(result: TickResult) -> None:
        nonlocal last_plan
        tick = next(ticks)
        if tick % EVERY == 0:
            x_d, x_t = controller.estimates
            stored.append({"tick": tick, "x_d": list(x_d), "wires_k": list(x_t), "last_plan_v": list(last_plan)})
        if result.solution is not None:
            last_plan = result.solution[: controller.qp.horizon]

    run_closed_loop(controller, PhysicalPlant(scenario, loaded.models), scenario.ticks, store)
    for deflection, velocity, wires_c in EDGES:
        stored.append({"tick": None, "x_d": [deflection, velocity], "wires_k": [t - AMBIENT_C for t in wires_c],
                       "last_plan_v": [0.0] * scenario.controller.horizon})
    return stored


if __name__ == "__main__":
    data = problems()
    Path(__file__).with_name("stored_joule_problems.json").write_text(json.dumps({SCENARIO: data}, indent=1))
    print(len(data), "problems")

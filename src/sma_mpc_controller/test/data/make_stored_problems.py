"""Writes stored_problems.json: QPs along closed-loop trajectories with their reference solutions.

Run from this directory after a change of the QP's formulation, and commit the result:
    python make_stored_problems.py
Each problem is the state pair the QP was built from, and the quadprog reference's plan and
slacks. The back-end tests compare every back end with these stored solutions.
"""

import itertools
import json
from pathlib import Path

from sma_beam_model.catalog import load_scenario
from sma_beam_model.plant import LinearPlant
from sma_mpc_controller.closed_loop import run_closed_loop
from sma_mpc_controller.config import MpcConfig
from sma_mpc_controller.controller import MpcController, TickResult

# The eq. 29 models as the plant, exactly as the controller knows them.
NOISE_FREE_AT_TS = {"plant.kind": "linear", "plant.step_s": None, "plant.deflection_noise_m": 0.0,
                    "plant.temperature_noise_c": 0.0, "plant.power_noise_w": 0.0}
EVERY = {"paper-simulation": 10, "paper-experiment": 100}  # 300 problems each


def problems(name: str) -> list[dict[str, list[float]]]:
    loaded = load_scenario(name, NOISE_FREE_AT_TS)
    scenario = loaded.scenario
    controller = MpcController(MpcConfig(scenario, loaded.models, solver="reference"))
    stored = []
    ticks = itertools.count()

    def store(result: TickResult) -> None:
        tick = next(ticks)
        if tick % EVERY[name] == 0:
            x_d, x_t = controller.estimates
            z = controller.solver.solve().z  # the same QP again, for the whole plan and the slacks
            stored.append({"tick": tick, "x_d": list(x_d), "x_t": list(x_t),
                           "u": list(z[: controller.qp.horizon]), "slacks": list(controller.qp.slacks(z))})

    run_closed_loop(controller, LinearPlant(scenario, loaded.models), scenario.ticks, store)
    return stored


if __name__ == "__main__":
    data = {name: problems(name) for name in EVERY}
    Path(__file__).with_name("stored_problems.json").write_text(json.dumps(data, indent=1))
    print({name: len(p) for name, p in data.items()})

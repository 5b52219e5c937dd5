"""`sma replay-controller BAG`: a recorded run's measurements through the controller core, and its
commands compared with the recorded ones. A lockstep run must be reproduced exactly on the machine
that made it. On another, the last bits may differ: OpenBLAS (DYNAMIC_ARCH) picks its kernels by
the CPU, so a bag made on one CPU replayed on another differed by up to 5.7e-11 V; `--tolerance`
says how far a command may be from the recorded one.

The controller is built from the settings the MPC published on mpc_settings (every parameter, the
hard ceilings) on the bag's own scenario and models; a settings change recorded during the run is
applied from the first tick after its stamp. A bag without mpc_settings cannot be replayed: it
does not say how its controller was set."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from sma_beam_model.model_file import BeamModels
from sma_beam_model.scenario import Scenario, parse_scenario
from sma_common import topics
from sma_common.sensors import SENSORS
from sma_mpc_controller.config import MpcConfig
from sma_mpc_controller.controller import MpcController
from sma_mpc_controller.measurements import Measurements, Reading
from sma_mpc_controller.parameters import config_from_settings_json
from sma_recording.errors import BagError
from sma_recording.reader import RunBag, Series, read_run


@dataclass(frozen=True)
class ReplayResult:
    ticks: int
    compared: int  # ticks with a recorded command answering them
    identical: int
    max_abs_difference_v: float

    def agrees(self, tolerance_v: float = 0.0) -> bool:
        """Every tick answered as recorded, to within `tolerance_v` (0: identical)."""
        return self.compared == self.ticks and self.max_abs_difference_v <= tolerance_v


def replay_controller(bag_path: Path) -> ReplayResult:
    bag = read_run(bag_path)
    deflection = bag.get(topics.TIP_DEFLECTION)
    sensors = [(sensor.name, bag.get(sensor.topic), next(iter(sensor.fields))) for sensor in SENSORS]
    commands, diagnostics = bag.get(topics.VOLTAGE_COMMAND), bag.get(topics.MPC_DIAGNOSTICS)
    if deflection is None or commands is None or diagnostics is None:
        raise BagError(f"{bag_path}: no closed-loop run (needs tip_deflection, voltage_command, mpc_diagnostics)")
    configs = recorded_configs(bag)
    controller = MpcController(configs[0][1])
    next_config = 1
    recorded: dict[int, float] = {}
    for stamp, voltage in zip(commands.stamp_ns.tolist(), commands.fields["voltage"].tolist(), strict=True):
        recorded.setdefault(stamp, voltage)  # the tick's answer, not the 0 V sent on stopping
    differences: list[float] = []
    for stamp in deflection.stamp_ns.tolist():
        while next_config < len(configs) and configs[next_config][0] < stamp:
            changed = controller.reconfigured(configs[next_config][1])
            changed.continue_from(controller)
            controller, next_config = changed, next_config + 1
        now = stamp * 1e-9
        readings = {name: _latest(series, field, stamp) for name, series, field in sensors}
        result = controller.step(now, Measurements(**readings))
        if stamp in recorded:
            differences.append(abs(result.voltage - recorded[stamp]))
    diffs = np.array(differences)
    return ReplayResult(len(deflection), int(diffs.size), int(np.sum(diffs == 0.0)),
                        float(diffs.max()) if diffs.size else float("nan"))


def _latest(series: Series | None, field: str, stamp_ns: int) -> Reading | None:
    """The newest reading stamped at or before `stamp_ns`."""
    if series is None:
        return None
    index = int(np.searchsorted(series.stamp_ns, stamp_ns, side="right")) - 1
    if index < 0:
        return None
    return Reading(float(series.fields[field][index]), series.stamp_ns[index] * 1e-9)


def recorded_configs(bag: RunBag) -> list[tuple[int, MpcConfig]]:
    """(stamp [ns], configuration) of each settings message the MPC published (mpc_settings), on the
    bag's own scenario and models; BagError when the bag has none."""
    settings = bag.get(topics.MPC_SETTINGS)
    if settings is None:
        raise BagError(f"{bag.path}: no {topics.MPC_SETTINGS} recorded, so the controller's settings are unknown "
                       "(record it, as `sma run` does)")
    scenario_data = yaml.safe_load(bag.scenario_text)

    def recorded_scenario(overrides: Mapping[str, object]) -> tuple[Scenario, BeamModels]:
        return parse_scenario(scenario_data, overrides), bag.models

    return [(stamp, config_from_settings_json(str(text), recorded_scenario))
            for stamp, text in zip(settings.stamp_ns.tolist(), settings.fields["parameters_json"], strict=True)]

"""`sma replay-controller BAG`: a recorded run's measurements through the controller core, and its
commands compared with the recorded ones. A lockstep run must be reproduced exactly."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sma_common import topics
from sma_mpc_controller.config import MpcConfig
from sma_mpc_controller.controller import MpcController
from sma_mpc_controller.measurements import Measurements, Reading

from .bag_reader import Series, read_run


@dataclass(frozen=True)
class ReplayResult:
    ticks: int
    compared: int  # ticks with a recorded command answering them
    identical: int
    max_abs_difference_v: float

    @property
    def exact(self) -> bool:
        return self.compared == self.ticks and self.identical == self.compared


def replay_controller(bag_path: Path) -> ReplayResult:
    bag = read_run(bag_path)
    deflection, temperature, power = (bag.get(t) for t in (topics.TIP_DEFLECTION, topics.WIRE_TEMPERATURE,
                                                           topics.WIRE_POWER))
    commands, diagnostics = bag.get(topics.VOLTAGE_COMMAND), bag.get(topics.MPC_DIAGNOSTICS)
    if deflection is None or commands is None or diagnostics is None:
        raise ValueError(f"{bag_path}: no closed-loop run (needs tip_deflection, voltage_command, mpc_diagnostics)")
    solver = str(diagnostics.fields["solver_name"][0])
    controller = MpcController(MpcConfig(bag.scenario, bag.models, solver=solver))
    recorded: dict[int, float] = {}
    for stamp, voltage in zip(commands.stamp_ns.tolist(), commands.fields["voltage"].tolist(), strict=True):
        recorded.setdefault(stamp, voltage)  # the tick's answer, not the 0 V sent on stopping
    differences: list[float] = []
    for index, stamp in enumerate(deflection.stamp_ns.tolist()):
        now = stamp * 1e-9
        result = controller.step(now, Measurements(Reading(float(deflection.fields["deflection"][index]), now),
                                                   _latest(temperature, "temperature", stamp),
                                                   _latest(power, "power", stamp)))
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

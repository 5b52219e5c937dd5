"""The closed loop without ROS: the controller core acting on a plant model, tick by tick."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from sma_beam_model.plant import Plant
from sma_beam_model.statespace import Matrix

from .controller import MpcController, TickResult
from .measurements import Measurements


@dataclass(frozen=True)
class Trajectory:
    """Per tick k (time k Ts): the measurements the controller saw and what it did."""

    time_s: Matrix
    deflection_m: Matrix
    temperature_c: Matrix
    power_w: Matrix
    ticks: list[TickResult]

    @property
    def voltage_v(self) -> Matrix:
        return np.array([tick.voltage for tick in self.ticks])


def run_closed_loop(controller: MpcController, plant: Plant, ticks: int,
                    on_tick: Callable[[TickResult], None] | None = None) -> Trajectory:
    """`ticks` controller periods of the closed loop; `on_tick` sees each tick's result as it comes
    (the controller's QP still holds that tick's vectors)."""
    ts = controller.sample_time_s
    times, deflections, temperatures, powers, results = [], [], [], [], []
    for k in range(ticks):
        now = k * ts
        sensed = plant.measure()
        times.append(now)
        deflections.append(sensed.deflection_m)
        temperatures.append(sensed.temperature_c)
        powers.append(sensed.power_w)
        result = controller.step(now, Measurements.at(now, sensed.deflection_m, sensed.temperature_c,
                                                      sensed.power_w))
        results.append(result)
        if on_tick is not None:
            on_tick(result)
        plant.advance(result.voltage, ts)
    return Trajectory(np.array(times), np.array(deflections), np.array(temperatures), np.array(powers), results)

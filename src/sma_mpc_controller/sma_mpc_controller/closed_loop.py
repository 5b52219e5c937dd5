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
    return _run(controller, plant, ticks, controller.sample_time_s, on_tick)


def run_open_loop(plant: Plant, ticks: int, sample_time_s: float) -> Trajectory:
    """The reference of the paper's figures: the same plant with u = 0."""
    return _run(None, plant, ticks, sample_time_s, None)


def _run(controller: MpcController | None, plant: Plant, ticks: int, ts: float,
         on_tick: Callable[[TickResult], None] | None) -> Trajectory:
    times, deflections, temperatures, powers, results = [], [], [], [], []
    for k in range(ticks):
        now = k * ts
        sensed = plant.measure()
        times.append(now)
        deflections.append(sensed.deflection_m)
        temperatures.append(sensed.temperature_c)
        powers.append(sensed.power_w)
        voltage = 0.0
        if controller is not None:
            result = controller.step(now, Measurements.at(now, sensed.deflection_m, sensed.temperature_c,
                                                          sensed.power_w))
            results.append(result)
            if on_tick is not None:
                on_tick(result)
            voltage = result.voltage
        plant.advance(voltage, ts)
    return Trajectory(np.array(times), np.array(deflections), np.array(temperatures), np.array(powers), results)

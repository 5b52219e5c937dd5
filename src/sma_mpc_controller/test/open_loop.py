"""The reference of the paper's figures: the same plant with u = 0, as a Trajectory without ticks."""

import numpy as np

from sma_mpc_controller.closed_loop import Trajectory


def run_open_loop(plant, ticks: int, sample_time_s: float) -> Trajectory:
    sensed = []
    for _ in range(ticks):
        sensed.append(plant.measure())
        plant.advance(0.0, sample_time_s)
    return Trajectory(np.arange(ticks) * sample_time_s, np.array([s.deflection_m for s in sensed]),
                      np.array([s.temperature_c for s in sensed]), np.array([s.power_w for s in sensed]), [])

"""Each wire's temperature on the simulated physical plant, which the sensor does not give (it
reads the hotter wire): reconstructed from the voltage the plant applied, through the same Joule
model (`sma_beam_model.joule`) the plant integrates, with the plant's own wires and ambient
(`plant.mismatch`).

The plant reports with each sample the voltage held over the period that ended at it, so in
lockstep the reconstruction is the plant's own state; in real time a command that came within a
period makes it approximate.
"""

from __future__ import annotations

import numpy as np

from sma_beam_model.plant import true_ambient_c, true_wires
from sma_beam_model.scenario import PlantKind
from sma_beam_model.thermal import above_ambient_k
from sma_common import topics
from sma_recording.reader import RunBag


def wire_temperatures_c(bag: RunBag) -> np.ndarray | None:
    """Shape (samples, 2): [positive wire, negative wire] in degC at each wire_power sample; None
    when the plant is not the physical one or the bag has no wire_power."""
    scenario = bag.scenario
    power = bag.get(topics.WIRE_POWER)
    if scenario.plant.kind is not PlantKind.PHYSICAL or power is None:
        return None
    wires = true_wires(bag.models, scenario.plant.mismatch, scenario.sample_time_s)
    ambient = true_ambient_c(scenario)
    start = scenario.initial.temperature_c
    state = np.full(2, 0.0 if start is None else above_ambient_k(start, ambient))
    voltages = power.fields["voltage"]
    temperatures = np.empty((voltages.size, 2))
    for k, held in enumerate(voltages):
        if k:
            state = np.array([wire.step(state, float(held))[i] for i, wire in enumerate(wires)])
        temperatures[k] = state
    return temperatures + ambient

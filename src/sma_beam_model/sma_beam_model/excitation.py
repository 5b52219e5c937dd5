"""The identification chirp of Sect. 4.1, shaped so that it cannot cook a Joule-heated wire.

A sine of amplitude a heats each wire behind the rectifier by a^2 / (4 R) on average (a^2 sin^2 / R
over the half of each period on its side): the paper's 8 V chirp would hold a wire of eq. 29's
parameters some 500 K above ambient. `shape_chirp` keeps the sweep (start_hz to end_hz over the
run, every frequency at the sample it has unshaped) and schedules the amplitude by the wires'
Joule model, taken on the hot side as the wire guard takes it (`WireGuardLimits`: resistance,
heat capacity and cooling `margin` lower, the ambient `ambient_margin_k` warmer):

- the envelope is the amplitude whose mean heating brings the wires' modelled mean temperature
  to `wire_limit_c` less `CHIRP_RIPPLE_MARGIN_K` as a first-order approach of `APPROACH_S`, then
  holds it there; never above the chirp's amplitude, and 0 V (a pause to cool) while the wires
  are above that aim;
- a supervisory clip under it: no voltage that takes the modelled hotter wire above
  `wire_limit_c` at the next sample (counted: the ripple margin leaves it idle on eq. 29's wires).

The envelope comes from the model, not from a sensor, so a scenario gives the same voltages on
the simulated plant and in `simulated_signals`; and, as `wire_limit_c` is below the guard's
cutoff on the same hot-side model, the shaped chirp never trips the guard.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .joule import JouleWires
from .model_file import BeamModels
from .scenario import CHIRP_RIPPLE_MARGIN_K, Chirp, Mode, PlantKind, Scenario
from .wire_guard import WireGuardLimits

APPROACH_S = 5.0  # the modelled mean wire temperature nears its aim with this time constant


@dataclass(frozen=True)
class ShapedChirp:
    voltages_v: np.ndarray  # per tick, the voltage held over it
    envelope_v: np.ndarray  # per tick, the amplitude the schedule allowed
    clipped_ticks: int  # ticks the supervisory clip cut the voltage
    peak_modelled_c: float  # the hot-side model's hotter wire, at its hottest


def shape_chirp(chirp: Chirp, sample_time_s: float, duration_s: float, wires: JouleWires, ambient_c: float,
                start_c: float) -> ShapedChirp:
    """The chirp over `duration_s` sampled at `sample_time_s`, its amplitude scheduled on `wires`
    (the model's, stepped at the sample time) so that both stay below `chirp.wire_limit_c`."""
    guard = WireGuardLimits()
    hot = wires.hot_side(guard.margin)
    warm_ambient_c = ambient_c + guard.ambient_margin_k
    limit_k = chirp.wire_limit_c - warm_ambient_c
    aim_k = limit_k - CHIRP_RIPPLE_MARGIN_K
    ticks = round(duration_s / sample_time_s)
    # Where the aim is held, mean heating = cooling: a^2 / (4 R) = h_c A_c T.
    heat_per_v2 = 1.0 / (4.0 * hot.resistance_ohm)
    positive_k = negative_k = max(start_c - warm_ambient_c, 0.0)
    peak_k = positive_k
    voltages, envelope = np.empty(ticks), np.empty(ticks)
    clipped = 0
    for k in range(ticks):
        mean_k = 0.5 * (positive_k + negative_k)
        budget_w = hot.heat_capacity_j_k * (hot.cooling_per_s * mean_k + (aim_k - mean_k) / APPROACH_S)
        amplitude = min(chirp.amplitude_v, math.sqrt(max(budget_w, 0.0) / heat_per_v2))
        wanted = amplitude * chirp.sine(k * sample_time_s, duration_s)
        # The most each wire's side may take: decay T + gain u^2 / R <= limit at the next sample.
        high = math.sqrt(max(limit_k - hot.decay * positive_k, 0.0) * hot.resistance_ohm / hot.gain)
        low = -math.sqrt(max(limit_k - hot.decay * negative_k, 0.0) * hot.resistance_ohm / hot.gain)
        voltage = min(max(wanted, low), high)
        clipped += voltage != wanted
        heat = voltage * voltage / hot.resistance_ohm
        positive_k = hot.decay * positive_k + (hot.gain * heat if voltage > 0 else 0.0)
        negative_k = hot.decay * negative_k + (hot.gain * heat if voltage < 0 else 0.0)
        peak_k = max(peak_k, positive_k, negative_k)
        voltages[k], envelope[k] = voltage, amplitude
    return ShapedChirp(voltages, envelope, clipped, warm_ambient_c + peak_k)


def open_loop_voltages(scenario: Scenario, models: BeamModels) -> np.ndarray:
    """Per tick, the voltage an open-loop run of the scenario holds: its chirp, shaped where the
    wires are Joule-heated (the physical plant); on eq. 29's linear plant the paper's chirp as
    published (that plant has no wire to cook: its temperature is eq. 5's linearisation); 0 V
    for a closed-loop scenario's reference run."""
    chirp = scenario.chirp
    if scenario.mode is not Mode.CHIRP or chirp is None:
        return np.zeros(scenario.ticks)
    ts = scenario.sample_time_s
    if scenario.plant.kind is PlantKind.PHYSICAL:
        return shape_chirp(chirp, ts, scenario.duration_s, JouleWires.from_eq5(models.thermal, ts),
                           scenario.ambient_temperature_c, scenario.initial_temperature_c).voltages_v
    return np.array([chirp.voltage_v(k * ts, scenario.duration_s) for k in range(scenario.ticks)])

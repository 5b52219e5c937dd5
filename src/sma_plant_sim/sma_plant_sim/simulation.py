"""The simulator's core, no ROS: samples at the controller's period, voltages held between them.

Time is kept in integer nanoseconds so that a sample's stamp, the command that answers it and
the clock all agree exactly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from sma_beam_model.excitation import open_loop_voltages
from sma_beam_model.joule import JouleWires
from sma_beam_model.model_file import BeamModels
from sma_beam_model.plant import PlantOutput, make_plant
from sma_beam_model.scenario import Mode, PlantKind, Scenario
from sma_beam_model.wire_guard import GuardTrip, WireGuard, WireGuardLimits

NANOSECONDS = 1_000_000_000


@dataclass(frozen=True)
class Sample:
    tick: int
    stamp_ns: int  # simulated time of the sample
    output: PlantOutput


class Simulation:
    """A scenario's plant, sampled `ticks` times; `apply` holds a voltage until the next sample.
    Every voltage goes through the simulated amplifier, which clips it to the scenario's
    amplifier_limit_v as a real one does, whoever commanded it; on the physical plant its thermal
    limit (`wire_guard.WireGuard`, fed only by the voltages it applied) gives 0 V while latched."""

    def __init__(self, scenario: Scenario, models: BeamModels, open_loop: bool = False) -> None:
        self.scenario = scenario
        self.ticks = scenario.ticks
        self.period_ns = round(scenario.sample_time_s * NANOSECONDS)
        self.open_loop = open_loop or scenario.mode is Mode.CHIRP
        self.plant = make_plant(scenario, models)  # read it, never advance it: apply() does
        self._steps_per_period = round(scenario.sample_time_s / self.plant.step_s)
        self._steps_in_period = 0
        self.tick = 0
        self.amplifier_limit_v = scenario.amplifier_limit_v
        self.clipped_commands = 0  # voltages beyond the amplifier's range, clipped
        self.applied_v = 0.0  # what the amplifier gives now
        self.guard = (WireGuard(JouleWires.from_eq5(models.thermal, self.plant.step_s),
                                scenario.ambient_temperature_c, scenario.initial_temperature_c, WireGuardLimits())
                      if scenario.plant.kind is PlantKind.PHYSICAL and scenario.plant.wire_guard else None)
        self.guard_trip: GuardTrip | None = None  # the latest latch of the guard, for the node to report
        self._open_loop_v = open_loop_voltages(scenario, models)

    def amplifier(self, voltage_v: float) -> float:
        """What the amplifier gives for `voltage_v`: clipped to its range, 0 V while its thermal
        limit is latched."""
        clipped = min(max(voltage_v, -self.amplifier_limit_v), self.amplifier_limit_v)
        self.clipped_commands += clipped != voltage_v
        return 0.0 if self.guard is not None and self.guard.latched is not None else clipped

    def _advance(self, voltage_v: float, duration_s: float) -> None:
        applied = self.applied_v = self.amplifier(voltage_v)
        self.plant.advance(applied, duration_s)
        if self.guard is not None:
            self.guard_trip = self.guard.applied(applied, duration_s) or self.guard_trip

    @property
    def done(self) -> bool:
        return self.tick >= self.ticks

    @property
    def stamp_ns(self) -> int:
        return self.tick * self.period_ns

    def sample(self) -> Sample:
        return Sample(self.tick, self.stamp_ns, self.plant.measure())

    def open_loop_voltage(self) -> float:
        """u with no controller: the chirp of an identification run (shaped on Joule-heated wires,
        `excitation.open_loop_voltages`), else 0 V (the paper's reference)."""
        return float(self._open_loop_v[self.tick])

    def apply(self, voltage_v: float) -> None:
        """Hold `voltage_v` over the period after the current sample, then move to the next one."""
        if self.done:
            raise RuntimeError("the simulation has finished")
        self._advance(voltage_v, self.scenario.sample_time_s)
        self.tick += 1

    @property
    def plant_step_s(self) -> float:
        return self.plant.step_s

    def advance_step(self, voltage_v: float) -> bool:
        """Real time: one plant step (the wall timer's period) under `voltage_v`; True when that
        completes a period, so the next sample is due."""
        if self.done:
            raise RuntimeError("the simulation has finished")
        self._advance(voltage_v, self.plant.step_s)
        self._steps_in_period += 1
        if self._steps_in_period < self._steps_per_period:
            return False
        self._steps_in_period = 0
        self.tick += 1
        return True


COMMAND_TIMEOUT_PERIODS = 3  # real time: no valid command for this many periods and the wire gets 0 V


class CommandHold:
    """The voltage the simulated amplifier holds, as a real rig's shield would: the last valid
    command, but 0 V once none has come for `timeout_s` (a dead or stalled controller never
    leaves a voltage standing), and 0 V for a non-finite one."""

    def __init__(self, timeout_s: float) -> None:
        self._timeout_s = timeout_s
        self._voltage = 0.0
        self._received_s = -math.inf
        self.timeouts = 0  # times the hold fell back to 0 V for want of commands

    def command(self, voltage_v: float, now_s: float) -> None:
        self._voltage = voltage_v if math.isfinite(voltage_v) else 0.0
        self._received_s = now_s

    def voltage(self, now_s: float) -> float:
        if self._voltage != 0.0 and now_s - self._received_s > self._timeout_s:
            self._voltage = 0.0
            self.timeouts += 1
        return self._voltage

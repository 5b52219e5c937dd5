"""The simulator core: lockstep and real-time stepping agree; the chirp is the paper's."""

import math

import numpy as np
import pytest

from sma_beam_model.catalog import load_scenario
from sma_beam_model.errors import ConfigError
from sma_plant_sim.simulation import CommandHold, Simulation


def test_lockstep_samples_at_the_sample_time_in_exact_nanoseconds():
    loaded = load_scenario("paper-simulation")
    sim = Simulation(loaded.scenario, loaded.models)
    stamps = []
    while not sim.done:
        stamps.append(sim.sample().stamp_ns)
        sim.apply(1.0)
    assert len(stamps) == 3000 and stamps[:3] == [0, 10_000_000, 20_000_000]
    with pytest.raises(RuntimeError):
        sim.apply(0.0)


def test_real_time_steps_reach_the_same_samples_as_lockstep():
    loaded = load_scenario("paper-simulation", {"duration_s": 0.1})
    lockstep, realtime = (Simulation(loaded.scenario, loaded.models) for _ in range(2))
    voltages = np.linspace(-8, 8, 10)
    expected, got = [], []
    for voltage in voltages:
        expected.append(lockstep.sample().output)
        lockstep.apply(voltage)
        got.append(realtime.sample().output)
        while not realtime.advance_step(voltage):
            pass
    assert [o.deflection_m for o in got] == pytest.approx([o.deflection_m for o in expected], rel=1e-12)


def test_identification_run_applies_the_linear_chirp():
    loaded = load_scenario("chirp-identification", {"duration_s": 1.0})
    sim = Simulation(loaded.scenario, loaded.models)
    assert sim.open_loop
    sim.tick = 250  # t = 0.25 s: phase 2 pi (1 * 0.25 + 14 * 0.25^2 / 2)
    assert sim.open_loop_voltage() == pytest.approx(8.0 * math.sin(2 * math.pi * (0.25 + 14 * 0.0625 / 2)))


def test_the_open_loop_reference_applies_zero_volts():
    loaded = load_scenario("paper-simulation")
    assert Simulation(loaded.scenario, loaded.models, open_loop=True).open_loop_voltage() == 0.0


def test_the_held_command_falls_to_zero_when_commands_stop_and_refuses_non_finite_ones():
    hold = CommandHold(timeout_s=0.03)
    assert hold.voltage(0.0) == 0.0  # nothing received yet
    hold.command(6.5, now_s=1.0)
    assert hold.voltage(1.029) == 6.5  # within the timeout
    assert hold.voltage(1.031) == 0.0 and hold.timeouts == 1  # a dead controller: 0 V
    assert hold.voltage(2.0) == 0.0 and hold.timeouts == 1
    hold.command(-3.0, now_s=2.0)
    assert hold.voltage(2.01) == -3.0
    hold.command(math.nan, now_s=2.02)
    assert hold.voltage(2.02) == 0.0


def test_the_simulated_amplifier_clips_any_command_to_its_range_as_a_real_one_does():
    """A rogue 100 V command reaches the plant as the amplifier's limit (the scenario's ±8 V by
    default, or plant.amplifier_limit_v), exactly as if that limit had been commanded."""
    loaded = load_scenario("paper-simulation")
    clipped, reference = Simulation(loaded.scenario, loaded.models), Simulation(loaded.scenario, loaded.models)
    assert clipped.amplifier_limit_v == 8.0
    for _ in range(20):
        clipped.apply(100.0)
        reference.apply(8.0)
    assert clipped.sample().output == reference.sample().output and clipped.clipped_commands == 20
    narrow = load_scenario("paper-simulation", {"plant.amplifier_limit_v": 2.0}).scenario
    assert Simulation(narrow, loaded.models).amplifier(-5.0) == -2.0
    with pytest.raises(ConfigError, match=r"plant\.amplifier_limit_v: must be a positive voltage"):
        load_scenario("paper-simulation", {"plant.amplifier_limit_v": 0.0})

"""The simulator core: lockstep and real-time stepping agree; the chirp is the paper's."""

import math

import numpy as np
import pytest

from sma_beam_model.catalog import load_scenario, shipped_scenarios
from sma_beam_model.errors import ConfigError
from sma_beam_model.scenario import Mode
from sma_beam_model.wire_guard import GuardTrip
from sma_mpc_controller.config import MpcConfig
from sma_mpc_controller.controller import MpcController
from sma_mpc_controller.measurements import Measurements
from sma_mpc_controller.safety import SafetyAction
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


def test_an_identification_chirp_on_joule_heated_wires_keeps_them_below_its_limit_without_the_guard():
    loaded = load_scenario("chirp-identification", {"plant.kind": "physical", "duration_s": 40.0})
    sim = Simulation(loaded.scenario, loaded.models)
    hottest_k, largest_v = 0.0, 0.0
    while not sim.done:
        voltage = sim.open_loop_voltage()
        sim.apply(voltage)
        hottest_k = max(hottest_k, float(np.max(sim.plant.wire_temperatures_k)))
        largest_v = max(largest_v, abs(voltage))
    assert sim.guard is not None and not sim.guard.trips
    assert 40.0 < loaded.scenario.ambient_temperature_c + hottest_k < loaded.scenario.chirp.wire_limit_c
    assert 1.5 < largest_v < 8.0  # shaped, yet exciting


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


def _closed_loop_on_a_lying_sensor(fault, seconds=20.0):
    """physical-simulation with the MPC fed a faulty temperature reading; the true hotter wire's peak."""
    loaded = load_scenario("physical-simulation", {"duration_s": seconds})
    scenario = loaded.scenario
    sim = Simulation(scenario, loaded.models)
    controller = MpcController(MpcConfig(scenario, loaded.models))
    lag = round(2.0 / scenario.sample_time_s)
    readings: list[float] = []
    peak = -math.inf
    while not sim.done:
        now = sim.tick * scenario.sample_time_s
        out = sim.sample().output
        readings.append(out.temperature_c)
        reading = {"stuck": 50.0, "offset": out.temperature_c - 15.0,
                   "lagging": readings[max(len(readings) - 1 - lag, 0)],
                   # a competing publisher's 50 degC wins the MPC's sample gate every other tick
                   "competing": 50.0 if sim.tick % 2 else out.temperature_c}[fault]
        sim.apply(controller.step(now, Measurements.at(now, out.deflection_m, reading, out.power_w)).voltage)
        peak = max(peak, max(sim.plant.wire_temperatures_k) + scenario.ambient_temperature_c)  # the true wires
    return sim, peak


@pytest.mark.parametrize("fault", ["stuck", "offset", "lagging", "competing"])
def test_a_lying_temperature_sensor_cannot_heat_the_wire_past_the_amplifiers_thermal_limit(fault):
    """The MPC believes a reading stuck at 50 degC (or 15 K low) and heats on; the amplifier's
    limit, fed only by the voltage it applied, gives 0 V before the true wire passes cutoff + 2 K."""
    sim, peak = _closed_loop_on_a_lying_sensor(fault)
    assert sim.guard is not None and sim.guard.trips.get(GuardTrip.MODEL_OVER_TEMPERATURE, 0) >= 1
    assert sim.guard.peak_c > sim.guard.limits.cutoff_c  # it was the guard that stopped the heating
    assert peak <= sim.guard.limits.cutoff_c + 2.0, peak


def test_an_honest_sensor_never_trips_the_amplifiers_thermal_limit():
    loaded = load_scenario("physical-simulation")
    sim = Simulation(loaded.scenario, loaded.models)
    controller = MpcController(MpcConfig(loaded.scenario, loaded.models))
    while not sim.done:
        now = sim.tick * loaded.scenario.sample_time_s
        out = sim.sample().output
        sim.apply(controller.step(now, Measurements.at(now, out.deflection_m, out.temperature_c, out.power_w)).voltage)
    assert sim.guard is not None and sim.guard.trips == {} and sim.guard.peak_c < sim.guard.limits.cutoff_c


CLOSED_LOOP_SCENARIOS = [name for name in shipped_scenarios() if load_scenario(name).scenario.mode is not Mode.CHIRP]


@pytest.mark.parametrize("name", CLOSED_LOOP_SCENARIOS)
def test_no_shipped_scenario_trips_any_protection_in_lockstep(name):
    """No false trips: each shipped closed-loop scenario, whole, with an honest sensor: the MPC
    never zeroes, the simulated amplifier never clips, its wire model never latches."""
    loaded = load_scenario(name)
    scenario = loaded.scenario
    sim = Simulation(scenario, loaded.models)
    controller = MpcController(MpcConfig(scenario, loaded.models))
    zeroed = []
    while not sim.done:
        now = sim.tick * scenario.sample_time_s
        out = sim.sample().output
        result = controller.step(now, Measurements.at(now, out.deflection_m, out.temperature_c, out.power_w))
        if result.safety_action not in (SafetyAction.NONE, SafetyAction.CLAMPED, SafetyAction.SHIFTED_PLAN):
            zeroed.append((sim.tick, result.safety_action.name))
        sim.apply(result.voltage)
    assert zeroed == [] and sim.clipped_commands == 0
    assert sim.guard_trip is None and (sim.guard is None or sim.guard.latched is None)

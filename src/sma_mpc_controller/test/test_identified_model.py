"""Closing the loop on identification: the MPC designed on models identified from the simulated
chirp (eq. 29 plant, the scenario's sensor noise) damps the eq. 29 plant as the true model does;
on Joule-heated wires that are not eq. 29's, the identified Joule model holds the band where
eq. 29's would not."""

import numpy as np
import pytest
from test_closed_loop import NOISE_FREE_AT_TS, settling_time_s

from sma_beam_model.catalog import load_scenario
from sma_beam_model.identification.identify import identify
from sma_beam_model.identification.recording import recording_from_signals, simulated_signals
from sma_beam_model.identification.structured import thermal_structure
from sma_beam_model.model_file import BeamModels
from sma_beam_model.plant import LinearPlant, PhysicalPlant
from sma_beam_model.scenario import ThermalKind
from sma_beam_model.thermal import thermal_figures
from sma_mpc_controller.adaptation import AdaptationSettings
from sma_mpc_controller.closed_loop import run_closed_loop
from sma_mpc_controller.config import MpcConfig
from sma_mpc_controller.controller import MpcController


@pytest.fixture(scope="module")
def identified_models() -> BeamModels:
    chirp = load_scenario("chirp-identification")
    result = identify(recording_from_signals(simulated_signals(chirp.scenario, chirp.models)))
    return BeamModels("identified", "test", result.deformation.model, result.thermal.model)


def test_the_mpc_on_the_identified_model_settles_within_5_percent_of_the_true_model(identified_models):
    loaded = load_scenario("paper-simulation", NOISE_FREE_AT_TS)
    scenario, truth = loaded.scenario, loaded.models

    def settling(models: BeamModels) -> float:
        closed = run_closed_loop(MpcController(MpcConfig(scenario, models)), LinearPlant(scenario, truth),
                                 scenario.ticks)
        limit = scenario.controller.temperature_max_c
        assert limit is not None and np.max(closed.temperature_c) <= limit + 0.5
        return settling_time_s(closed)

    assert settling(identified_models) == pytest.approx(settling(truth), rel=0.05)


# A wire that is not eq. 29's: resistance 20 % lower (it heats 25 % more per volt), heat capacity
# 10 % and cooling 20 % lower. The MPC on eq. 29 takes it out of the band (only its filtered wire
# estimate keeps it from the 60 degC cutoff); identified from a chirp, it is held in band.
WIRE_OFF_EQ29 = {"resistance": 0.8, "heat_capacity": 0.9, "cooling": 0.8}


def _wire_off_eq29(models: BeamModels) -> BeamModels:
    figures = thermal_figures(models.thermal)
    thermal = thermal_structure(1 / (figures.heat_capacity_j_k * WIRE_OFF_EQ29["heat_capacity"]),
                                WIRE_OFF_EQ29["cooling"] / figures.time_constant_s,
                                2 / (figures.wire_resistance_ohm * WIRE_OFF_EQ29["resistance"]))
    return BeamModels("wire-off-eq29", "test", models.deformation, thermal)


@pytest.fixture(scope="module")
def joule_wire():
    """The wire's true models, and what `identify` makes of a chirp recorded on it."""
    chirp = load_scenario("chirp-identification", {"plant.kind": "physical"})
    truth = _wire_off_eq29(chirp.models)
    result = identify(recording_from_signals(simulated_signals(chirp.scenario, truth)))
    return truth, result


def test_a_chirp_on_joule_wires_identifies_their_joule_model_within_5_percent(joule_wire):
    truth, result = joule_wire
    assert result.thermal_kind is ThermalKind.JOULE  # chosen by the fit: eq. 5 fits worse
    assert result.thermal_candidates["joule"] > result.thermal_candidates["linear-eq5"] + 10.0
    true, fitted = thermal_figures(truth.thermal), thermal_figures(result.thermal.model)
    assert fitted.wire_resistance_ohm == pytest.approx(true.wire_resistance_ohm, rel=0.05)
    assert fitted.heat_capacity_j_k == pytest.approx(true.heat_capacity_j_k, rel=0.05)
    assert fitted.time_constant_s == pytest.approx(true.time_constant_s, rel=0.05)
    ambient = result.thermal.parameters["ambient_temperature"]
    assert ambient.value == pytest.approx(22.0, abs=0.5) and 0 < ambient.standard_error < 0.5
    assert result.joule is not None and result.joule.structure == "shared"


def _physical_run(scenario, plant_models: BeamModels, mpc_models: BeamModels):
    """physical-simulation on the true wire, the MPC on `mpc_models` as they are (no online
    adaptation, which would mend a wrong model: test_adaptation): settling, each wire's range and
    the band violation of the hotter and the colder wire [K s]."""
    plant = PhysicalPlant(scenario, plant_models)
    wires = []
    config = MpcConfig(scenario, mpc_models, adaptation=AdaptationSettings(thermal_adaptation=False))
    closed = run_closed_loop(MpcController(config), plant, scenario.ticks,
                             lambda _: wires.append(plant.wire_temperatures_k.copy()))
    wires_c = np.array(wires) + scenario.ambient_temperature_c
    c, ts = scenario.controller, scenario.sample_time_s
    violation = float(np.sum(np.clip(wires_c - c.temperature_max_c, 0, None))
                      + np.sum(np.clip(c.temperature_min_c - wires_c[100:], 0, None))) * ts  # after 1 s
    return settling_time_s(closed), wires_c.max(), violation


def test_the_mpc_on_the_identified_joule_model_holds_the_band_on_a_wire_that_eq29_overheats(joule_wire):
    truth, result = joule_wire
    scenario = load_scenario("physical-simulation", {"plant.deflection_noise_m": 0.0,
                                                     "plant.temperature_noise_c": 0.0}).scenario
    identified = BeamModels("identified", "test", truth.deformation, result.thermal.model)
    eq29 = load_scenario("physical-simulation").models
    settling_true, _, violation_true = _physical_run(scenario, truth, truth)
    settling, hottest, violation = _physical_run(scenario, truth, identified)
    _, hottest_eq29, violation_eq29 = _physical_run(scenario, truth, eq29)
    # The model the wire is not: out of the band (55.12 degC, 1.04 K s against the identified 0.016).
    assert hottest_eq29 > 55.1 and violation_eq29 > max(0.5, 20 * violation)
    assert hottest < 55.5 and violation <= violation_true + 0.5
    assert settling == pytest.approx(settling_true, rel=0.05)

"""Identification (paper Sect. 4.1) against the models that made the data: eq. 29 through the
simulated plant with the chirp-identification scenario's sensor noise, and known systems."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.signal import dlsim

from sma_beam_model.catalog import load_scenario
from sma_beam_model.discretize import zoh
from sma_beam_model.errors import ConfigError, DataError
from sma_beam_model.identification.identify import Identification, Structure, check_fit, identify
from sma_beam_model.identification.recording import (
    DEFLECTION,
    POWER,
    TEMPERATURE,
    VOLTAGE,
    recording_from_signals,
    simulated_signals,
)
from sma_beam_model.identification.responses import forced_response, free_responses
from sma_beam_model.identification.subspace import po_moesp
from sma_beam_model.identification.validation import FitGrid
from sma_beam_model.statespace import StateSpace


def chirp_signals(duration_s: float = 300.0, **plant: object) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """The shipped chirp-identification run (eq. 29 plant, its sensor noise), as recorded."""
    overrides = {"duration_s": duration_s, **{f"plant.{name}": value for name, value in plant.items()}}
    loaded = load_scenario("chirp-identification", overrides)
    return simulated_signals(loaded.scenario, loaded.models)


@pytest.fixture(scope="module")
def identified() -> Identification:
    return identify(recording_from_signals(chirp_signals()))


def test_the_structured_fit_recovers_eq29_from_the_shipped_chirp(identified: Identification, paper) -> None:
    true_k, true_d = -paper.deformation.A[1, 0], -paper.deformation.A[1, 1]
    p = identified.deformation.parameters
    assert p["natural_frequency"].value == pytest.approx(math.sqrt(true_k) / (2 * math.pi), rel=0.01)
    assert p["gain_per_mass"].value == pytest.approx(paper.deformation.B[1, 0], rel=0.01)
    assert p["damping_ratio"].value == pytest.approx(true_d / (2 * math.sqrt(true_k)), rel=0.10)
    t = identified.thermal.parameters
    assert t["power_rate_per_volt"].value == pytest.approx(paper.thermal.B[0, 0], rel=0.05)
    assert t["inverse_heat_capacity"].value == pytest.approx(paper.thermal.A[1, 0], rel=0.05)
    assert t["cooling_rate"].value == pytest.approx(-paper.thermal.A[1, 1], rel=0.05)
    assert t["ambient_temperature"].value == pytest.approx(22.0, abs=0.5)
    # The standard errors are those of the estimates: the truth lies within a few of them.
    for name, truth in (("stiffness_per_mass", true_k), ("damping_per_mass", true_d)):
        assert abs(p[name].value - truth) < 5 * p[name].standard_error


def test_the_free_model_fits_the_validation_data_to_90_percent(identified: Identification, paper) -> None:
    assert identified.validation_fit_percent["deflection_free"] >= 90.0
    frequency = math.sqrt(np.linalg.det(identified.free_deformation.model.A)) / (2 * math.pi)
    assert frequency == pytest.approx(math.sqrt(-paper.deformation.A[1, 0]) / (2 * math.pi), rel=0.01)
    assert identified.free_deformation.model.C.tolist() == [[1.0, 0.0]]  # eq. 2's basis [q, q']
    assert identified.warnings == []


def test_validation_blocks_are_kept_out_of_the_fit() -> None:
    grid = FitGrid.of(0.001, 300_000, 0.01)
    validation = grid.resampled_validation
    assert validation.size == 30_000
    assert validation.mean() == pytest.approx(0.2, abs=0.01)
    assert 10 < np.count_nonzero(np.diff(validation.astype(int)) == 1) < 30  # interleaved, not one tail
    with pytest.raises(ConfigError, match="ts: must be a whole multiple"):
        FitGrid.of(0.001, 1000, 0.0015)


def test_simulation_by_filters_matches_a_state_space_loop(rng: np.random.Generator, paper) -> None:
    for continuous in (paper.deformation, paper.thermal):
        model = zoh(continuous, 0.001)
        u, x0 = rng.standard_normal(5000), rng.standard_normal(2)
        _, expected, _ = dlsim((model.A, model.B, model.C, np.zeros((model.C.shape[0], 1)), 0.001), u, x0=x0)
        filtered = forced_response(model, u) + np.tensordot(x0, free_responses(model, u.size), axes=1)
        np.testing.assert_allclose(filtered.T, expected, rtol=1e-7, atol=1e-9 * np.abs(expected).max())


def test_po_moesp_recovers_a_known_system_from_noisy_data(rng: np.random.Generator) -> None:
    poles = 0.97 * np.exp(np.array([0.2j, -0.2j]))
    a = np.array([[2 * poles.real[0], -abs(poles[0]) ** 2], [1.0, 0.0]])
    model = StateSpace(a, np.array([[1.0], [0.0]]), np.array([[0.3, 0.5]]), 1.0)
    u = rng.standard_normal(20_000)
    y = forced_response(model, u)[0] + 0.01 * rng.standard_normal(u.size)
    found, _, singular = po_moesp([(u[:12_000], y[:12_000]), (u[12_000:], y[12_000:])], order=2, block_rows=10)
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(found)), np.sort_complex(poles), atol=2e-3)
    assert singular[1] > 100 * singular[2]  # the order shows in the singular values


def _corrupt(signals, name, change):
    stamps, values = signals[name]
    return {**signals, name: change(stamps, values.copy())}


@pytest.fixture(scope="module")
def short_chirp() -> dict[str, tuple[np.ndarray, np.ndarray]]:
    return chirp_signals(30.0)


def test_a_short_chirp_identifies(short_chirp) -> None:
    result = identify(recording_from_signals(short_chirp))
    check_fit(result, 50.0, Structure.BOTH)


def _nan_run(stamps, values):
    values[1000:1010] = np.nan
    return stamps, values


def _saturated(stamps, values):
    return stamps, np.minimum(values, np.quantile(values, 0.9))


def _few_gaps(stamps, values):
    keep = np.ones(stamps.size, bool)
    keep[[500, 501, 9000]] = False
    values[3000] = np.nan
    return stamps[keep], values[keep]


@pytest.mark.parametrize(("name", "change", "message"), [
    (DEFLECTION, lambda s, v: (s[:0], v[:0]), "tip_deflection.deflection: missing"),
    (TEMPERATURE, _nan_run, "wire_temperature.temperature: 10 samples in a row missing or not finite from t = 1.000 s"),
    (DEFLECTION, _saturated, "tip_deflection.deflection: saturated: stays at"),
    (POWER, lambda s, v: (s[:9000], v[:9000]), "recording: too short: 9.00 s"),
    (VOLTAGE, lambda s, v: (s, np.zeros_like(v)), "wire_power.voltage: does not vary"),
])
def test_bad_data_is_a_clear_error(short_chirp, name, change, message) -> None:
    with pytest.raises(DataError) as error:
        recording_from_signals(_corrupt(short_chirp, name, change))
    assert message in str(error.value)


def test_a_few_missing_samples_are_interpolated_and_counted(short_chirp) -> None:
    recording = recording_from_signals(_corrupt(short_chirp, DEFLECTION, _few_gaps))
    assert recording.repaired == {DEFLECTION: 4}
    assert recording.samples == 29_999


def test_thermal_outliers_are_removed_and_counted(short_chirp) -> None:
    def spikes(stamps, values):
        values[[2000, 7000, 15000]] += 30.0
        return stamps, values

    clean = recording_from_signals(short_chirp)
    recording = recording_from_signals(_corrupt(short_chirp, TEMPERATURE, spikes))
    assert recording.repaired == {TEMPERATURE: 3}
    assert np.max(np.abs(recording.temperature_c - clean.temperature_c)) < 0.2


def test_an_input_that_misses_the_resonance_is_refused() -> None:
    loaded = load_scenario("chirp-identification", {"duration_s": 30.0})
    signals = simulated_signals(loaded.scenario, loaded.models, lambda t: 8.0 * math.sin(2 * math.pi * 2.0 * t))
    with pytest.raises(DataError, match=r"wire_power\.voltage: does not excite the beam's resonance"):
        identify(recording_from_signals(signals))


def test_a_fit_below_the_minimum_is_refused() -> None:
    noisy = recording_from_signals(chirp_signals(30.0, deflection_noise_m=2e-4))
    result = identify(noisy)
    assert result.validation_fit_percent["deflection_paper"] < 50.0
    assert any(w.startswith("deflection_paper: validation fit") for w in result.warnings)
    with pytest.raises(DataError, match=r"deflection_paper: validation fit .* is below the minimum 50 %"):
        check_fit(result, 50.0, Structure.PAPER)

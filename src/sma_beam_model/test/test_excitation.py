"""The identification chirp on Joule-heated wires: shaped to stay below its wire limit (on the wire
guard's hot-side model, so on any wire within the guard's margins), still sweeping 1 to 15 Hz;
unshaped it would pass the guard's cutoff. On the linear plant it is the paper's chirp."""

import numpy as np
import pytest
from scipy.signal import welch

from sma_beam_model.catalog import load_scenario
from sma_beam_model.errors import ConfigError
from sma_beam_model.excitation import open_loop_voltages, shape_chirp
from sma_beam_model.joule import JouleWires
from sma_beam_model.wire_guard import WireGuardLimits

PHYSICAL_CHIRP = {"plant.kind": "physical", "duration_s": 60.0}


def _wires(loaded, hot=0.0):
    """Both wires' model at the scenario's sample time; `hot` lower R, heat capacity and cooling."""
    return JouleWires.from_eq5(loaded.models.thermal, loaded.scenario.sample_time_s).hot_side(hot)


def _peak_c(wires, voltages, ambient_c, start_c):
    """The hotter wire's peak under `voltages`, stepped sample by sample: an independent integration."""
    state, peak = np.full(2, start_c - ambient_c), start_c - ambient_c
    for held in voltages:
        state = wires.step(state, float(held))
        peak = max(peak, float(state.max()))
    return ambient_c + peak


def test_the_paper_chirp_would_pass_the_guard_cutoff_on_joule_wires_and_the_shaped_one_stays_below_its_limit():
    loaded = load_scenario("chirp-identification", PHYSICAL_CHIRP)
    scenario = loaded.scenario
    ambient = scenario.ambient_temperature_c
    unshaped = np.array([scenario.chirp.voltage_v(k * scenario.sample_time_s, scenario.duration_s)
                         for k in range(scenario.ticks)])
    assert _peak_c(_wires(loaded), unshaped, ambient, ambient) > WireGuardLimits().cutoff_c + 100.0
    shaped = open_loop_voltages(scenario, loaded.models)
    limit = scenario.chirp.wire_limit_c
    guard = WireGuardLimits()
    # The model's wires, and the worst wire within the guard's margins (hotter parameters, warmer air).
    assert _peak_c(_wires(loaded), shaped, ambient, ambient) < limit
    worst = _peak_c(_wires(loaded, guard.margin), shaped, ambient + guard.ambient_margin_k, ambient)
    assert limit - 2.0 < worst < limit  # close to the limit: the schedule uses the room it has


def test_the_shaped_chirp_still_sweeps_its_whole_band_at_a_held_amplitude():
    loaded = load_scenario("chirp-identification", PHYSICAL_CHIRP)
    scenario = loaded.scenario
    shaped = shape_chirp(scenario.chirp, scenario.sample_time_s, scenario.duration_s, _wires(loaded),
                         scenario.ambient_temperature_c, scenario.initial_temperature_c)
    assert shaped.clipped_ticks == 0  # the schedule alone keeps the limit on the model's wires
    assert shaped.envelope_v.min() > 1.5 and shaped.envelope_v[0] < scenario.chirp.amplitude_v
    frequencies, density = welch(shaped.voltages_v, fs=1.0 / scenario.sample_time_s, nperseg=4096)
    excited = frequencies[density > 0.01 * density.max()]
    assert excited.min() < 1.5 and excited.max() > 14.5 and excited.max() < 16.0


def test_a_hot_start_pauses_the_chirp_until_the_wires_have_cooled():
    loaded = load_scenario("chirp-identification", {**PHYSICAL_CHIRP, "initial.temperature_c": 58.0})
    scenario = loaded.scenario
    shaped = shape_chirp(scenario.chirp, scenario.sample_time_s, scenario.duration_s, _wires(loaded),
                         scenario.ambient_temperature_c, scenario.initial_temperature_c)
    assert np.all(shaped.voltages_v[:1000] == 0.0)  # a second of cooling at least
    assert np.any(shaped.voltages_v != 0.0)
    ambient = scenario.ambient_temperature_c
    assert _peak_c(_wires(loaded), shaped.voltages_v, ambient, 58.0) == pytest.approx(58.0)


def test_on_the_linear_plant_the_chirp_is_the_papers():
    loaded = load_scenario("chirp-identification", {"duration_s": 2.0})
    scenario = loaded.scenario
    times = np.arange(scenario.ticks) * scenario.sample_time_s
    sweep = (scenario.chirp.end_hz - scenario.chirp.start_hz) * times**2 / (2 * scenario.duration_s)
    expected = 8.0 * np.sin(2 * np.pi * (scenario.chirp.start_hz * times + sweep))
    assert open_loop_voltages(scenario, loaded.models) == pytest.approx(expected, abs=1e-9)


def test_a_closed_loop_scenario_holds_zero_volts_open_loop():
    loaded = load_scenario("physical-simulation", {"duration_s": 1.0})
    assert not np.any(open_loop_voltages(loaded.scenario, loaded.models))


@pytest.mark.parametrize(("limit", "says"), [(60.0, "below the wire guard's cutoff 60 degC"),
                                             (23.5, "leaves no room to heat the wires")])
def test_a_wire_limit_that_the_guard_or_the_ambient_leaves_no_room_for_is_refused(limit, says):
    with pytest.raises(ConfigError) as error:
        load_scenario("chirp-identification", {**PHYSICAL_CHIRP, "chirp.wire_limit_c": limit})
    assert error.value.field == "chirp.wire_limit_c" and says in error.value.problem

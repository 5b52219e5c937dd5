"""Scenario files: valid ones load with overrides; every kind of bad value is refused, naming the field."""

import copy

import pytest
import yaml

from sma_beam_model.errors import ConfigError
from sma_beam_model.scenario import Mode, load_scenario_file, parse_scenario
from sma_beam_model.typed_config import parse_assignment

GOOD = {
    "format": "sma-scenario/1", "name": "test", "sample_time_s": 0.01, "duration_s": 30.0,
    "ambient_temperature_c": 22.0, "mode": "closed_loop",
    "controller": {"horizon": 10, "output_weight": 1.0, "input_weight": 1e-9, "voltage_min_v": -8.0,
                   "voltage_max_v": 8.0, "temperature_min_c": 50.0, "temperature_max_c": 55.0,
                   "power_min_w": 0.0, "power_max_w": 1.0, "soft_state_limits": True},
    "initial": {"deflection_m": 0.005, "temperature_c": 50.0},
}


def test_good_scenario_loads_with_defaults():
    scenario = parse_scenario(GOOD)
    assert scenario.mode is Mode.CLOSED_LOOP
    assert scenario.ticks == 3000
    assert scenario.initial.velocity_m_s == 0.0 and scenario.initial.power_w == 0.0
    assert scenario.controller.has_thermal_limits


def test_overrides_replace_values_and_are_validated():
    overrides = dict(parse_assignment(text) for text in
                     ["controller.horizon=20", "initial.deflection_m=0.002", "controller.power_max_w=null"])
    scenario = parse_scenario(GOOD, overrides)
    assert scenario.controller.horizon == 20
    assert scenario.initial.deflection_m == 0.002
    assert scenario.controller.power_max_w is None
    with pytest.raises(ConfigError) as error:
        parse_scenario(GOOD, {"controller.horizon": 0})
    assert error.value.field == "controller.horizon"


@pytest.mark.parametrize(("key", "field"), [("controller.horizn", "controller.horizn"),
                                            ("nothing", "nothing"),
                                            ("initial.deflection_m.x", "initial.deflection_m")])
def test_unknown_override_key_is_refused(key, field):
    with pytest.raises(ConfigError) as error:
        parse_scenario(GOOD, {key: 1})
    assert error.value.field == field


BAD = {
    "zero sample time": ("sample_time_s", 0.0, "sample_time_s"),
    "negative sample time": ("sample_time_s", -0.001, "sample_time_s"),
    "NaN sample time": ("sample_time_s", float("nan"), "sample_time_s"),
    "duration shorter than a tick": ("duration_s", 0.001, "duration_s"),
    "negative output weight": ("controller.output_weight", -1.0, "controller.output_weight"),
    "negative input weight": ("controller.input_weight", -1e-9, "controller.input_weight"),
    "zero input weight": ("controller.input_weight", 0.0, "controller.input_weight"),
    "NaN weight": ("controller.output_weight", float("nan"), "controller.output_weight"),
    "lower voltage above upper": ("controller.voltage_min_v", 9.0, "controller.voltage_min_v"),
    "voltage range without 0 V": ("controller.voltage_min_v", 1.0, "controller.voltage_min_v"),
    "lower temperature above upper": ("controller.temperature_min_c", 60.0, "controller.temperature_min_c"),
    "lower power above upper": ("controller.power_min_w", 2.0, "controller.power_min_w"),
    "horizon not an integer": ("controller.horizon", 10.5, "controller.horizon"),
    "horizon a string": ("controller.horizon", "ten", "controller.horizon"),
    "flag not a boolean": ("controller.soft_state_limits", "yes", "controller.soft_state_limits"),
    "unknown mode": ("mode", "open", "mode"),
    "unknown key": ("controller.gain", 3.0, "controller.gain"),
    "unknown section": ("plant2", {}, "plant2"),
    "section not a mapping": ("initial", 5, "initial"),
    "chirp mode without chirp": ("mode", "chirp", "chirp"),
}


@pytest.mark.parametrize("case", BAD)
def test_bad_scenario_file_is_refused_naming_the_field(tmp_path, case):
    key, value, field = BAD[case]
    data = copy.deepcopy(GOOD)
    node = data
    *parents, last = key.split(".")
    for part in parents:
        node = node[part]
    node[last] = value
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError) as error:
        load_scenario_file(path)
    assert (error.value.source, error.value.field) == (str(path), field)


def test_missing_required_key_is_refused():
    data = copy.deepcopy(GOOD)
    del data["sample_time_s"]
    with pytest.raises(ConfigError) as error:
        parse_scenario(data)
    assert error.value.field == "sample_time_s" and "missing" in str(error.value)


def test_chirp_above_nyquist_is_refused():
    data = dict(GOOD, mode="chirp", chirp={"amplitude_v": 8.0, "start_hz": 1.0, "end_hz": 60.0})
    with pytest.raises(ConfigError) as error:
        parse_scenario(data)
    assert error.value.field == "chirp.end_hz"


def test_assignment_needs_an_equals_sign():
    with pytest.raises(ConfigError, match="key=value"):
        parse_assignment("controller.horizon")


def test_plant_step_must_divide_the_sample_time():
    with pytest.raises(ConfigError) as error:
        parse_scenario(dict(GOOD, plant={"step_s": 0.003}))
    assert error.value.field == "plant.step_s"
    assert parse_scenario(dict(GOOD, plant={"step_s": 0.001})).plant_step_s == 0.001


@pytest.mark.parametrize(("key", "value"), [("kind", "quantum"), ("deflection_noise_m", -1.0), ("seed", -3)])
def test_bad_plant_settings_are_refused(key, value):
    with pytest.raises(ConfigError) as error:
        parse_scenario(dict(GOOD, plant={key: value}))
    assert error.value.field == f"plant.{key}"

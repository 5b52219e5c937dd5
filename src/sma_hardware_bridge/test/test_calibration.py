"""Calibration: raw volts to SI, and every bad file refused with the field named."""

import math

import pytest
import yaml

from sma_beam_model.errors import ConfigError
from sma_hardware_bridge.calibration import calibration_from_dict, load_calibration, with_new_key
from sma_hardware_bridge.options import BridgeOptions
from sma_hardware_bridge.protocol import SampleFrame
from sma_hardware_bridge.session import load_key

GOOD = {"laser": {"gain": 0.002, "offset": -0.001}, "voltage_monitor": {"gain": 2.0},
        "current_monitor": {"gain": 0.5, "offset": 0.1}, "temperature": {"gain": 10.0, "offset": 20.0},
        "amplifier_gain": 2.0, "output_range_v": 5.0}


def test_raw_channels_become_si_and_power_is_voltage_times_current():
    reading = calibration_from_dict(GOOD).calibrated(SampleFrame(1, 0, 1.5, 3.0, 2.0, 3.2))
    assert reading.deflection_m == pytest.approx(0.002)
    assert reading.voltage_v == 6.0 and reading.current_a == pytest.approx(1.1)
    assert reading.power_w == pytest.approx(6.6) and reading.temperature_c == pytest.approx(52.0)


def test_a_power_channel_is_read_where_the_rig_has_one():
    calibration = calibration_from_dict({**GOOD, "power": {"gain": 10.0}})
    assert calibration.calibrated(SampleFrame(1, 0, 0.0, 3.0, 2.0, None, 0.05)).power_w == pytest.approx(0.5)
    assert calibration.calibrated(SampleFrame(1, 0, 0.0, 3.0, 2.0, None, None)).power_w == pytest.approx(6.6)


def test_without_a_temperature_channel_there_is_no_temperature():
    data = {k: v for k, v in GOOD.items() if k != "temperature"}
    assert calibration_from_dict(data).calibrated(SampleFrame(1, 0, 0.0, 0.0, 0.0, 1.0)).temperature_c is None


def test_the_output_is_the_amplifier_voltage_over_its_gain_within_the_daq_range():
    calibration = calibration_from_dict(GOOD)
    assert calibration.output_v(4.0) == 2.0 and calibration.output_v(-40.0) == -5.0


@pytest.mark.parametrize(("change", "field"), [
    ({"laser": None}, "laser"), ({"laser": {"offset": 1.0}}, "laser.gain"),
    ({"laser": {"gain": 0.0}}, "laser.gain"), ({"laser": {"gain": "x"}}, "laser.gain"),
    ({"voltage_monitor": {"gain": math.nan}}, "voltage_monitor.gain"),
    ({"current_monitor": {"gain": 1.0, "offest": 0.0}}, "current_monitor.offest"),
    ({"amplifier_gain": 0.0}, "amplifier_gain"), ({"output_range_v": -1.0}, "output_range_v"),
    ({"lazer": {"gain": 1.0}}, "lazer"), ({"temperature": {"gain": math.inf}}, "temperature.gain"),
    ({"device_watchdog_ms": 0.0}, "device_watchdog_ms"), ({"device_watchdog_ms": "3"}, "device_watchdog_ms"),
    ({"key_file": ""}, "key_file"), ({"key_file": "missing.key"}, "key_file"),
])
def test_a_bad_field_is_refused_by_name(change, field):
    data = {**GOOD, **change}
    data = {k: v for k, v in data.items() if v is not None}
    with pytest.raises(ConfigError) as refused:
        calibration_from_dict(data)
    assert refused.value.field == field


def test_a_file_error_names_the_file(tmp_path):
    path = tmp_path / "rig.yaml"
    path.write_text("laser: {gain: 0}\n")
    with pytest.raises(ConfigError, match=r"rig\.yaml: "):
        load_calibration(path)
    with pytest.raises(ConfigError, match="cannot read"):
        load_calibration(tmp_path / "missing.yaml")


def test_the_key_file_is_found_beside_the_calibration_and_the_watchdog_defaults_to_three_periods(tmp_path):
    copy = with_new_key(write_yaml(tmp_path / "shipped.yaml", GOOD), tmp_path)
    calibration = load_calibration(copy)
    assert calibration.key == load_key(tmp_path / "rig.key") and calibration.watchdog_s(0.01) == pytest.approx(0.03)
    assert calibration_from_dict({**GOOD, "device_watchdog_ms": 2.5}).watchdog_s(0.01) == pytest.approx(0.0025)


def test_a_link_to_a_rig_needs_a_key_and_a_daq_card_does_not():
    with pytest.raises(ConfigError, match=r"key_file: .*authenticated"):
        BridgeOptions(device="udp").check_against(calibration_from_dict(GOOD))
    BridgeOptions(device="nidaqmx").check_against(calibration_from_dict(
        {k: v for k, v in GOOD.items() if k != "temperature"}))


def write_yaml(path, data):
    path.write_text(yaml.safe_dump(data))
    return path

"""`sma identify` on a real recorded chirp: from `sma run chirp-identification` to a model file that
`sma describe` and `sma run` load; on Joule-heated wires the chirp is shaped, its report says how
hot they got, and the Joule thermal model is the one identified; bad data is a one-line error
with exit code 2."""

import json

import pytest
import yaml
from conftest import sma


def test_a_recorded_chirp_identifies_to_a_model_file_that_loads(ros_env, tmp_path):
    run = tmp_path / "chirp"
    recorded = sma("run", "chirp-identification", "--set", "duration_s=20", "--out", str(run), env=ros_env)
    assert recorded.returncode == 0, recorded.stderr
    chirp_report = json.loads((run / "report.json").read_text())
    assert chirp_report["mode"] == "chirp" and chirp_report["max_abs_voltage_v"] == pytest.approx(8.0, abs=0.01)
    assert not chirp_report["chirp"]["shaped"] and "the paper's, on the linear plant" in recorded.stdout
    result = sma("identify", str(run), "--structure", "both", env=ros_env)
    assert result.returncode == 0, result.stderr
    assert "reading: " in result.stderr  # progress
    model, free = run / "identified.yaml", run / "identified-free.yaml"
    report = json.loads((run / "identified.validation.json").read_text())
    assert report["model_files"] == [str(model), str(free)]
    assert (run / "identified.validation.png").stat().st_size > 0
    assert report["samples"] == 19_999 and report["recorded_sample_time_s"] == 0.001
    errors = report["reference_model"]["relative_error"]
    assert abs(errors["stiffness_per_mass"]) < 0.01 and abs(errors["gain_per_mass"]) < 0.05
    assert "stiffness_per_mass" in yaml.safe_load(model.read_text())["provenance"]
    described = sma("describe", "paper-simulation", "--set", f"model={model}", "--json", env=ros_env)
    assert described.returncode == 0, described.stderr
    assert json.loads(described.stdout)["model"]["name"] == "identified"
    for path in (model, free):
        assert sma("describe", "paper-experiment", "--set", f"model={path}", env=ros_env).returncode == 0


def test_bad_data_is_a_one_line_error(ros_env, tmp_path):
    run = tmp_path / "short"
    assert sma("run", "chirp-identification", "--set", "duration_s=3", "--out", str(run), env=ros_env).returncode == 0
    for source, message in ((run, "sma identify: error: recording: too short: 3.00 s"),
                            (tmp_path / "nothing", "neither a bag directory nor a run directory")):
        result = sma("identify", str(source), env=ros_env)
        assert result.returncode == 2
        last = result.stderr.strip().splitlines()[-1]
        assert message in last and "Traceback" not in result.stderr
    assert not (run / "identified.yaml").exists()


def test_a_chirp_on_joule_heated_wires_is_shaped_and_its_report_says_how_hot_they_got(ros_env, tmp_path):
    run = tmp_path / "physical-chirp"
    recorded = sma("run", "chirp-identification", "--set", "plant.kind=physical", "--set", "duration_s=30",
                   "--out", str(run), env=ros_env)
    assert recorded.returncode == 0, recorded.stderr
    report = json.loads((run / "report.json").read_text())
    assert report["chirp"]["shaped"] and report["chirp"]["wire_limit_c"] == 55.0
    assert 1.5 < report["max_abs_voltage_v"] < 8.0
    assert 40.0 < report["temperature_c"]["max"] < 55.0
    for wire in report["wire_temperatures_c"].values():
        assert wire["max"] < 55.0 and wire["above_limit_k_s"] == 0.0
    assert report["amplifier"]["trips"] == {} and report["dropped_messages"] == 0
    assert "keep the wires below 55 degC" in recorded.stdout and "peak wire temperature" in recorded.stdout
    (run / "report.json").unlink()
    again = sma("report", str(run), "--json", env=ros_env)  # recomputed from the one bag
    assert again.returncode == 0, again.stderr
    assert json.loads(again.stdout) == report and (run / "report.png").stat().st_size > 0
    identified = sma("identify", str(run), env=ros_env)  # the thermal structure the data decide
    assert identified.returncode == 0, identified.stderr
    validation = json.loads((run / "identified.validation.json").read_text())
    assert validation["thermal_kind"] == "joule" and "thermal structure: joule" in identified.stdout
    errors = validation["reference_model"]["relative_error"]
    assert abs(errors["power_rate_per_volt"]) < 0.01 and abs(errors["cooling_rate"]) < 0.05

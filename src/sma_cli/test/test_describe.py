"""`sma describe`: every shipped scenario describes itself; bad input is a clear error, exit 2."""

import json

import numpy as np
import pytest

from sma_beam_model import catalog
from sma_beam_model.design import mpc_design
from sma_cli.main import main


@pytest.mark.parametrize("name", ["paper-simulation", "paper-experiment", "chirp-identification"])
def test_every_design_scenario_is_shipped_and_describes_itself(name, capsys):
    assert main(["describe", name]) == 0
    text = capsys.readouterr().out
    for heading in ("== Settings ==", "== Physical figures ==", "== Discrete models", "== Dual-mode cost",
                    "K (1, 2)", "P_f (2, 2)", "H (10, 10)", "G (10, 2)", "Input constraints"):
        assert heading in text


def test_json_matches_the_design_it_describes(capsys):
    assert main(["describe", "paper-simulation", "--json"]) == 0
    description = json.loads(capsys.readouterr().out)
    loaded = catalog.load_scenario("paper-simulation")
    design = mpc_design(loaded.scenario, loaded.models)
    np.testing.assert_array_equal(description["cost"]["H"], design.cost.H)
    np.testing.assert_array_equal(description["cost"]["K"], design.cost.K)
    np.testing.assert_array_equal(description["discrete"]["deformation"]["A"], design.deformation.A)
    assert description["constraints"]["thermal"]["groups"] == ["P upper", "P lower", "T upper", "T lower"]
    assert len(description["constraints"]["thermal"]["A"]) == 40
    assert description["scenario"]["controller"]["temperature_max_c"] == 55.0
    figures = description["physical_figures"]
    assert figures["deformation"]["natural_frequency_hz"] == pytest.approx(8.1976, abs=1e-4)
    assert figures["thermal"]["time_constant_s"] == pytest.approx(34.376, abs=1e-3)


def test_overrides_reach_the_design(capsys):
    assert main(["describe", "paper-simulation", "--json", "--set", "controller.horizon=4",
                 "--set", "controller.temperature_min_c=null"]) == 0
    description = json.loads(capsys.readouterr().out)
    assert np.array(description["cost"]["H"]).shape == (4, 4)
    assert description["constraints"]["thermal"]["groups"] == ["P upper", "P lower", "T upper"]


def test_paper_experiment_has_no_thermal_rows(capsys):
    assert main(["describe", "paper-experiment", "--json"]) == 0
    description = json.loads(capsys.readouterr().out)
    assert description["constraints"]["thermal"]["A"] == []
    assert description["discrete"]["sample_time_s"] == 0.001


@pytest.mark.parametrize(("argv", "named"), [
    (["describe", "paper-simulation", "--set", "controller.input_weight=-1"], "controller.input_weight"),
    (["describe", "paper-simulation", "--set", "controller.horizn=3"], "controller.horizn"),
    (["describe", "paper-simulation", "--set", "horizon"], "key=value"),
    (["describe", "no-such-scenario"], "no-such-scenario"),
])
def test_bad_input_is_a_clear_error(argv, named, capsys):
    assert main(argv) == 2
    error = capsys.readouterr().err
    assert error.startswith("sma: error:") and named in error


def test_a_scenario_file_with_a_relative_model_path_loads(tmp_path, capsys):
    (tmp_path / "beam.yaml").write_text(catalog.model_path("paper-eq29").read_text())
    scenario = catalog.scenario_path("paper-simulation").read_text().replace(
        "model: paper-eq29", "model: beam.yaml")
    (tmp_path / "mine.yaml").write_text(scenario)
    assert main(["describe", str(tmp_path / "mine.yaml")]) == 0
    assert "Scenario paper-simulation" in capsys.readouterr().out

"""The model file: eq. 29 ships as the default; every kind of bad file is refused, naming the field."""

import copy

import numpy as np
import pytest
import yaml

from sma_beam_model.catalog import load_model, model_path
from sma_beam_model.errors import ConfigError
from sma_beam_model.model_file import load_model_file, parse_models

GOOD = yaml.safe_load(model_path("paper-eq29").read_text())


def test_shipped_default_is_eq29(paper):
    np.testing.assert_array_equal(paper.deformation.A, [[0, 1], [-2653, -0.2727]])
    np.testing.assert_array_equal(paper.deformation.B, [[0], [8.979e-4]])
    np.testing.assert_array_equal(paper.thermal.A, [[0, 0], [1.004, -0.02909]])
    np.testing.assert_array_equal(paper.thermal.B, [[1.830], [0]])
    assert not paper.deformation.is_discrete and not paper.thermal.is_discrete


def test_physical_parameters_and_discrete_models_load(tmp_path):
    data = copy.deepcopy(GOOD)
    data["deformation"] = {"time": "continuous", "physical": {
        "mass_kg": 1.0, "damping_n_s_m": 0.2727, "stiffness_n_m": 2653.0, "force_per_volt_n_v": 8.979e-4}}
    data["thermal"] = {"time": "discrete", "sample_time_s": 0.01, "A": [[1, 0], [0.01, 0.9997]],
                       "B": [[0.0183], [0.0]]}
    path = tmp_path / "model.yaml"
    path.write_text(yaml.safe_dump(data))
    models = load_model(str(path))
    np.testing.assert_allclose(models.deformation.A, GOOD["deformation"]["A"])
    assert models.thermal.sample_time_s == 0.01


def mutated(change):
    data = copy.deepcopy(GOOD)
    change(data)
    return data


BAD_FILES = {
    "wrong shape of A": (lambda d: d["deformation"].update(A=[[0, 1, 0], [1, 2, 3]]), "deformation.A"),
    "B rows do not match A": (lambda d: d["thermal"].update(B=[[1.83], [0], [0]]), "thermal.B"),
    "NaN entry": (lambda d: d["thermal"]["A"][1].__setitem__(1, float("nan")), "thermal.A"),
    "infinite entry": (lambda d: d["deformation"]["B"][1].__setitem__(0, float("inf")), "deformation.B"),
    "non-numeric entry": (lambda d: d["deformation"]["A"][0].__setitem__(0, "zero"), "deformation.A"),
    "zero sample time": (lambda d: d["deformation"].update(time="discrete", sample_time_s=0.0),
                         "deformation.sample_time_s"),
    "negative sample time": (lambda d: d["thermal"].update(time="discrete", sample_time_s=-0.01),
                             "thermal.sample_time_s"),
    "discrete without sample time": (lambda d: d["thermal"].update(time="discrete"), "thermal.sample_time_s"),
    "unknown top-level key": (lambda d: d.update(colour="blue"), "colour"),
    "unknown model key": (lambda d: d["deformation"].update(D=[[0]]), "deformation.D"),
    "unknown physical key": (lambda d: d.update(deformation={"time": "continuous", "physical": {
        "mass_kg": 1, "damping_n_s_m": 0, "stiffness_n_m": 1, "force_per_volt_n_v": 1, "mass_g": 2}}),
        "deformation.physical.mass_g"),
    "negative mass": (lambda d: d.update(deformation={"time": "continuous", "physical": {
        "mass_kg": -1, "damping_n_s_m": 0, "stiffness_n_m": 1, "force_per_volt_n_v": 1}}),
        "deformation.physical.mass_kg"),
    "missing thermal model": (lambda d: d.pop("thermal"), "thermal"),
    "missing B": (lambda d: d["thermal"].pop("B"), "thermal.B"),
    "wrong units": (lambda d: d["deformation"].update(units={"state": ["mm", "mm/s"], "input": "V",
                                                              "output": ["mm"]}), "deformation.units"),
    "wrong format": (lambda d: d.update(format="other/2"), "format"),
    "three-state model": (lambda d: d["deformation"].update(A=np.eye(3).tolist(), B=[[0], [0], [1]],
                                                             C=[[1, 0, 0]]), "deformation.A"),
}


@pytest.mark.parametrize("case", BAD_FILES)
def test_bad_model_file_is_refused_naming_the_field(tmp_path, case):
    change, field = BAD_FILES[case]
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(mutated(change)))
    with pytest.raises(ConfigError) as error:
        load_model_file(path)
    assert (error.value.source, error.value.field) == (str(path), field)
    assert str(path) in str(error.value)


def test_unreadable_model_file_names_the_file(tmp_path):
    path = tmp_path / "broken.yaml"
    path.write_text("deformation: [unclosed")
    with pytest.raises(ConfigError, match=r"broken\.yaml"):
        load_model_file(path)


def test_not_a_mapping_is_refused():
    with pytest.raises(ConfigError, match="must be a mapping"):
        parse_models([1, 2, 3])


def test_models_compare_by_their_matrices(paper):
    again = load_model("paper-eq29")
    assert again == paper and again is not paper
    assert again.deformation != again.thermal

"""The model file: both models of a beam (deformation, thermal), continuous or discrete, in YAML.

    format: sma-beam-model/1
    name: ...
    provenance: where the numbers came from
    deformation:              # state [q, q'] in [m, m/s], input u [V], output q [m]
      time: continuous        # or: discrete, with sample_time_s
      A: [[..], [..]]  B: [[..], [..]]  C: [[1, 0]]
      # or instead of A, B, C:  physical: {mass_kg, damping_n_s_m, stiffness_n_m, force_per_volt_n_v}
    thermal:                  # state [P, T above ambient] in [W, K], input u [V]
      time: continuous
      A: ..  B: ..  C: ..
      # or:  physical: {mass_kg, specific_heat_j_kg_k, convection_w_m2_k, surface_area_m2, resistance_ohm}
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from .deformation import DEFLECTION_OUTPUT, BeamParameters, deformation_model
from .errors import ConfigError
from .statespace import StateSpace
from .thermal import WireParameters, thermal_model
from .typed_config import from_mapping

FORMAT = "sma-beam-model/1"


@dataclass(frozen=True)
class BeamModels:
    """The deformation and thermal models of one beam, with where they came from."""

    name: str
    provenance: str
    deformation: StateSpace
    thermal: StateSpace


@dataclass(frozen=True)
class _Section:
    units: dict[str, Any]
    default_output: np.ndarray
    output_rows: int
    physical: type
    build: Callable[[Any], StateSpace]


_SECTIONS = {
    "deformation": _Section({"state": ["m", "m/s"], "input": "V", "output": ["m"]},
                            DEFLECTION_OUTPUT, 1, BeamParameters, deformation_model),
    "thermal": _Section({"state": ["W", "K"], "input": "V", "output": ["W", "K"]},
                        np.eye(2), 2, WireParameters, thermal_model),
}


def load_model_file(path: str | Path) -> BeamModels:
    """Read and validate a model file; every error names the file and the field."""
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as error:
        raise ConfigError("model file", f"cannot be read: {error}", source=path) from None
    try:
        return parse_models(data)
    except ConfigError as error:
        raise error.in_file(path) from None


def parse_models(data: object) -> BeamModels:
    """Validate the mapping of a model file."""
    if not isinstance(data, Mapping):
        raise ConfigError("model file", "must be a mapping")
    unknown = sorted(set(data) - {"format", "name", "provenance", "deformation", "thermal"})
    if unknown:
        raise ConfigError(str(unknown[0]), "unknown key")
    if data.get("format") != FORMAT:
        raise ConfigError("format", f"must be {FORMAT!r}, got {data.get('format')!r}")
    for key in ("name", "provenance"):
        if not isinstance(data.get(key), str):
            raise ConfigError(key, "missing or not a string")
    models = {name: _parse_section(data.get(name), name, spec) for name, spec in _SECTIONS.items()}
    return BeamModels(data["name"], data["provenance"], models["deformation"], models["thermal"])


def _parse_section(data: object, name: str, spec: _Section) -> StateSpace:
    if not isinstance(data, Mapping):
        raise ConfigError(name, "missing or not a mapping")
    unknown = sorted(set(data) - {"time", "sample_time_s", "units", "A", "B", "C", "physical"})
    if unknown:
        raise ConfigError(f"{name}.{unknown[0]}", "unknown key")
    if "units" in data and data["units"] != spec.units:
        raise ConfigError(f"{name}.units", f"must be {spec.units} (SI, temperature above ambient)")
    time = data.get("time")
    if time not in ("continuous", "discrete"):
        raise ConfigError(f"{name}.time", f"must be 'continuous' or 'discrete', got {time!r}")
    sample_time_s = _sample_time_s(data.get("sample_time_s"), time == "discrete", name)

    if "physical" in data:
        if time == "discrete" or any(k in data for k in "ABC"):
            raise ConfigError(f"{name}.physical", "give either physical parameters (continuous) or A, B, C")
        return spec.build(from_mapping(spec.physical, data["physical"], f"{name}.physical"))
    return _matrices(data, name, spec, sample_time_s)


def _sample_time_s(sample_time: object, discrete: bool, name: str) -> float | None:
    """The section's sample time: a positive number for a discrete model, absent for a continuous one."""
    if not discrete:
        if sample_time is not None:
            raise ConfigError(f"{name}.sample_time_s", "only a discrete model has a sample time")
        return None
    if isinstance(sample_time, bool) or not isinstance(sample_time, (int, float)) or not sample_time > 0:
        raise ConfigError(f"{name}.sample_time_s", f"must be a positive time in seconds, got {sample_time!r}")
    return float(sample_time)


def _matrices(data: Mapping[str, Any], name: str, spec: _Section, sample_time_s: float | None) -> StateSpace:
    """The section's model given as A, B (and C, else the section's default output)."""
    for key in ("A", "B"):
        if key not in data:
            raise ConfigError(f"{name}.{key}", "missing")
    try:
        model = StateSpace(data["A"], data["B"], data.get("C", spec.default_output), sample_time_s)
    except ConfigError as error:
        raise ConfigError(f"{name}.{error.field}", error.problem) from None
    if model.n_states != 2 or model.n_inputs != 1:
        raise ConfigError(f"{name}.A", f"must be a 2-state, 1-input model, got {model.n_states} states "
                          f"and {model.n_inputs} inputs")
    if model.C.shape[0] != spec.output_rows:
        raise ConfigError(f"{name}.C", f"must have {spec.output_rows} row(s), got {model.C.shape[0]}")
    return model


def models_to_yaml(models: BeamModels, comment: str = "") -> str:
    """The model file of `models` (matrices in full precision), which `load_model_file` reads back."""
    sections: dict[str, Any] = {}
    for name, spec in _SECTIONS.items():
        model: StateSpace = getattr(models, name)
        section: dict[str, Any] = {"time": "discrete" if model.is_discrete else "continuous"}
        if model.is_discrete:
            section["sample_time_s"] = model.sample_time_s
        section |= {"units": spec.units, **{key: getattr(model, key).tolist() for key in "ABC"}}
        sections[name] = section
    data = {"format": FORMAT, "name": models.name, "provenance": models.provenance, **sections}
    header = "".join(f"# {line}\n" for line in comment.splitlines())
    return header + yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=100)

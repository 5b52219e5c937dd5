"""The models and scenarios shipped with this package, looked up by name, and files given by path."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from .errors import ConfigError
from .model_file import BeamModels, load_model_file
from .scenario import Scenario, load_scenario_file

DATA_DIR = Path(str(resources.files(__package__) / "data"))
SCENARIO_DIR = DATA_DIR / "scenarios"


def shipped_models() -> list[str]:
    return sorted(path.stem for path in DATA_DIR.glob("*.yaml"))


def shipped_scenarios() -> list[str]:
    return sorted(path.stem for path in SCENARIO_DIR.glob("*.yaml"))


def model_path(reference: str, relative_to: Path | None = None) -> Path:
    """A shipped model's file, or `reference` as a path (relative paths against `relative_to`)."""
    if reference in shipped_models():
        return DATA_DIR / f"{reference}.yaml"
    path = Path(reference)
    if not path.is_absolute() and relative_to is not None:
        path = relative_to / path
    return path


def load_model(reference: str, relative_to: Path | None = None) -> BeamModels:
    """A shipped model by name, or a model file by path."""
    return load_model_file(model_path(reference, relative_to))


def scenario_path(reference: str) -> Path:
    """A shipped scenario's file, or `reference` itself if it is a YAML file."""
    shipped = SCENARIO_DIR / f"{reference}.yaml"
    if shipped.is_file():
        return shipped
    path = Path(reference)
    if path.suffix in (".yaml", ".yml") and path.is_file():
        return path
    raise ConfigError("scenario", f"no scenario {reference!r}: neither a YAML file nor one of "
                      f"{', '.join(shipped_scenarios())}")


@dataclass(frozen=True)
class LoadedScenario:
    scenario: Scenario
    models: BeamModels
    path: Path


def load_scenario(reference: str, overrides: Mapping[str, object] | None = None,
                  model: str | None = None) -> LoadedScenario:
    """The scenario (with overrides) and its models: `model` if given, else the scenario's own
    (a model path in a scenario file is relative to that file)."""
    path = scenario_path(reference)
    scenario = load_scenario_file(path, overrides)
    models = load_model(model) if model else load_model(scenario.model, relative_to=path.parent)
    return LoadedScenario(scenario, models, path)

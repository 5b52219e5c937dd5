"""The shipped scenario files, looked up by name, and scenario files given by path."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from sma_beam_model.errors import ConfigError
from sma_beam_model.model_file import BeamModels, load_model
from sma_beam_model.scenario import Scenario, load_scenario_file

SCENARIO_DIR = Path(str(resources.files(__package__) / "scenarios"))


def shipped_scenarios() -> list[str]:
    return sorted(path.stem for path in SCENARIO_DIR.glob("*.yaml"))


def scenario_path(reference: str) -> Path:
    """A shipped scenario's file, or `reference` itself if it is a file."""
    shipped = SCENARIO_DIR / f"{reference}.yaml"
    if shipped.is_file():
        return shipped
    path = Path(reference)
    if path.suffix in (".yaml", ".yml") and path.is_file():
        return path
    raise ConfigError("scenario", f"no scenario {reference!r}: neither a file nor one of "
                      f"{', '.join(shipped_scenarios())}")


@dataclass(frozen=True)
class LoadedScenario:
    scenario: Scenario
    models: BeamModels
    path: Path


def load(reference: str, overrides: Mapping[str, object] | None = None) -> LoadedScenario:
    """The scenario (with overrides) and its models; a model path is relative to the scenario file."""
    path = scenario_path(reference)
    scenario = load_scenario_file(path, overrides)
    return LoadedScenario(scenario, load_model(scenario.model, relative_to=path.parent), path)

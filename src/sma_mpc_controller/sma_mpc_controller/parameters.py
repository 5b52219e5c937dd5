"""The MPC node's ROS parameters, generated from the settings' own declarations
(`sma_beam_model.settings`), and the one function that turns their values into an `MpcConfig`.
Nothing else reads parameters.

Every declared setting of the scenario (its Ts, ambient and controller section), of the QP, the
estimator and the safety layer, and the hard ceilings, is a parameter of the same name (or of the
name its declaration gives). Defaults come from the scenario file named by `scenario`. A setting
that can be off (a limit) is NaN when it is; a hard ceiling is NaN to take the starting value.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Iterator, Mapping
from dataclasses import replace

from sma_beam_model.catalog import LoadedScenario, load_scenario
from sma_beam_model.errors import ConfigError
from sma_beam_model.model_file import BeamModels
from sma_beam_model.scenario import ControllerSettings, Scenario
from sma_beam_model.settings import (
    DeclaredSetting,
    ParameterSpec,
    ParameterValue,
    declared_settings,
    options_from_parameters,
    parameter_spec,
    parameter_specs_of,
    parameter_value,
)
from sma_common import published_counts

from .adaptation import AdaptationSettings
from .config import HardCeilings, MpcConfig, SafetySettings
from .estimator import EstimatorSettings
from .qp import QpSettings
from .solvers import DEFAULT_SOLVER, SOLVERS

SCENARIO_DESCRIPTION = "Shipped scenario name or scenario YAML file: the defaults of every other parameter"
MODEL_FILE_DESCRIPTION = "Model YAML file or shipped model name; empty: the scenario's"
SOLVER_DESCRIPTION = f"QP back end: {', '.join(SOLVERS)}"
# The node's own parameters, outside the controller's configuration (not recorded with it).
NODE_SPECS = (ParameterSpec(published_counts.PARAMETER, "", published_counts.DESCRIPTION, read_only=True),)


# Where each group of declared settings lives: (dotted prefix in a scenario, or None for the
# controller's own settings; the class).
_SCENARIO_GROUPS: tuple[tuple[str, type], ...] = (("", Scenario), ("controller.", ControllerSettings))
_OWN_GROUPS: tuple[type, ...] = (QpSettings, SafetySettings, EstimatorSettings, AdaptationSettings)


def _scenario_settings() -> Iterator[tuple[str, DeclaredSetting]]:
    """(dotted scenario key, declaration) of every scenario value that is a parameter."""
    for prefix, cls in _SCENARIO_GROUPS:
        for declared in declared_settings(cls):
            yield prefix + declared.field, declared


def scenario_keys() -> dict[str, str]:
    """Parameter name -> the dotted scenario key it overrides."""
    return {declared.name: key for key, declared in _scenario_settings()}


def parameter_specs(loaded: LoadedScenario, scenario: str, model_file: str) -> list[ParameterSpec]:
    """Every parameter of the node, with the scenario's values as defaults."""
    specs = [ParameterSpec("scenario", scenario, SCENARIO_DESCRIPTION, read_only=True),
             ParameterSpec("model_file", model_file, MODEL_FILE_DESCRIPTION, read_only=True)]
    specs += parameter_specs_of(loaded.scenario) + parameter_specs_of(loaded.scenario.controller)
    specs.append(ParameterSpec("solver", DEFAULT_SOLVER, SOLVER_DESCRIPTION))
    for group in _OWN_GROUPS:
        specs += parameter_specs_of(group())
    specs += [parameter_spec(d, None) for d in declared_settings(HardCeilings)]  # NaN: the starting value
    return specs


# Where the scenario and models come from, given the parameters' overrides of scenario values.
ScenarioSource = Callable[[Mapping[str, object]], tuple[Scenario, BeamModels]]


def config_from_parameters(values: Mapping[str, ParameterValue], ceilings: HardCeilings | None = None,
                           source: ScenarioSource | None = None) -> MpcConfig:
    """The controller configuration for these parameter values, within `ceilings` (None: those the
    values themselves set, for the configuration a node starts with); ConfigError names the parameter.
    The scenario is the one named by `scenario` and `model_file`, unless `source` gives it (a
    recorded run carries its own)."""
    overrides = {key: parameter_value(declared, values) for key, declared in _scenario_settings()}
    try:
        if source is None:
            loaded = load_scenario(str(values["scenario"]), overrides, str(values["model_file"]) or None)
            scenario, models = loaded.scenario, loaded.models
        else:
            scenario, models = source(overrides)
        config = MpcConfig(scenario=scenario, models=models, solver=str(values["solver"]),
                           qp=options_from_parameters(QpSettings, values),
                           estimator=options_from_parameters(EstimatorSettings, values),
                           adaptation=options_from_parameters(AdaptationSettings, values),
                           safety=options_from_parameters(SafetySettings, values))
        if ceilings is None:
            ceilings = _starting_ceilings(config, values)
        return replace(config, ceilings=ceilings)
    except ConfigError as error:
        names = {key: name for name, key in scenario_keys().items()}
        if error.field in names:  # a scenario value set by a parameter: the parameter is to blame
            raise ConfigError(names[error.field], error.problem) from None
        raise


def parameter_values(specs: list[ParameterSpec], given: Mapping[str, object]) -> dict[str, ParameterValue]:
    """Every parameter's value: the defaults of `specs`, with `given` (e.g. from a command line)
    checked for name and type as the node's declarations would."""
    by_name = {spec.name: spec for spec in specs}
    values: dict[str, ParameterValue] = {spec.name: spec.default for spec in specs}
    for name, value in given.items():
        spec = by_name.get(name)
        if spec is None:
            raise ConfigError(name, f"mpc_node has no such parameter (it has {', '.join(sorted(values))})")
        if isinstance(spec.default, float) and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)  # 5 for a double parameter, as ROS YAML allows
        if type(value) is not type(spec.default):
            raise ConfigError(name, f"must be a {type(spec.default).__name__}, got {value!r}")
        if spec.range is not None and not spec.range[0] <= value <= spec.range[1]:  # type: ignore[operator]
            raise ConfigError(name, f"must be within {spec.range[0]} .. {spec.range[1]}, got {value!r}")
        values[name] = value
    return values


def settings_json(values: Mapping[str, ParameterValue], ceilings: HardCeilings) -> str:
    """The parameters as recorded on mpc_settings: every value, the hard ceilings resolved."""
    recorded = dict(values)
    recorded.update({d.name: getattr(ceilings, d.field) for d in declared_settings(HardCeilings)})
    return json.dumps(recorded, sort_keys=True)


def config_from_settings_json(text: str, source: ScenarioSource) -> MpcConfig:
    """The configuration that a recorded mpc_settings message describes."""
    values = json.loads(text)
    try:
        ceilings = HardCeilings(**{d.field: float(values[d.name]) for d in declared_settings(HardCeilings)})
        return config_from_parameters(values, ceilings, source)
    except KeyError as missing:
        raise ConfigError("mpc_settings", f"has no parameter {missing.args[0]}: recorded by an older MPC that "
                          "did not have it; record the run again") from None


def _starting_ceilings(config: MpcConfig, values: Mapping[str, ParameterValue]) -> HardCeilings:
    """The ceilings a node starts with: those given, and the starting configuration's own for the rest."""
    own = config.own_ceilings()
    chosen: dict[str, float] = {}
    for declared in declared_settings(HardCeilings):
        value = float(values[declared.name])
        chosen[declared.field] = getattr(own, declared.field) if math.isnan(value) else value
    return HardCeilings(**chosen)

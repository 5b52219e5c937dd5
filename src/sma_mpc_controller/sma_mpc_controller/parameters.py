"""The MPC node's ROS parameters: each declared once, with description and range, and the one
function that turns their values into an `MpcConfig`. Nothing else reads parameters.

Defaults come from the scenario file named by `scenario`; every controller value of the scenario
is a parameter of its own. A limit set to NaN means "no limit".
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace

from sma_beam_model.catalog import LoadedScenario, load_scenario
from sma_beam_model.errors import ConfigError
from sma_beam_model.model_file import BeamModels
from sma_beam_model.scenario import Scenario

from .config import HardCeilings, MpcConfig, SafetySettings
from .estimator import EstimatorSettings
from .qp import QpSettings
from .solvers import DEFAULT_SOLVER, SOLVERS

ParameterValue = bool | int | float | str

# Parameters that override a scenario value: parameter name -> dotted scenario key.
SCENARIO_KEYS = {
    "sample_time_s": "sample_time_s",
    "ambient_temperature_c": "ambient_temperature_c",
    "horizon": "controller.horizon",
    "output_weight": "controller.output_weight",
    "input_weight": "controller.input_weight",
    "voltage_min_v": "controller.voltage_min_v",
    "voltage_max_v": "controller.voltage_max_v",
    "temperature_min_c": "controller.temperature_min_c",
    "temperature_max_c": "controller.temperature_max_c",
    "power_min_w": "controller.power_min_w",
    "power_max_w": "controller.power_max_w",
    "soft_state_limits": "controller.soft_state_limits",
}
OPTIONAL_LIMITS = {"temperature_min_c", "temperature_max_c", "power_min_w", "power_max_w",
                   "over_temperature_cutoff_c"}
# Read-only hard ceilings, fixed at start; NaN: the starting configuration's own limits.
CEILINGS = {"hard_voltage_limit_v": "voltage_v", "hard_cutoff_c": "cutoff_c",
            "hard_max_data_age_s": "max_data_age_s"}


SCENARIO_DESCRIPTION = "Shipped scenario name or scenario YAML file: the defaults of every other parameter"
MODEL_FILE_DESCRIPTION = "Model YAML file or shipped model name; empty: the scenario's"


@dataclass(frozen=True)
class ParameterSpec:
    name: str
    default: ParameterValue
    description: str
    read_only: bool = False
    range: tuple[float, float] | None = None  # inclusive bounds for a number


def parameter_specs(loaded: LoadedScenario, scenario: str, model_file: str) -> list[ParameterSpec]:
    """Every parameter of the node, with the scenario's values as defaults."""
    s, c = loaded.scenario, loaded.scenario.controller
    qp, estimator, safety = QpSettings(), EstimatorSettings(), SafetySettings()

    def limit(value: float | None) -> float:
        return math.nan if value is None else value

    return [
        ParameterSpec("scenario", scenario, SCENARIO_DESCRIPTION, read_only=True),
        ParameterSpec("model_file", model_file, MODEL_FILE_DESCRIPTION, read_only=True),
        ParameterSpec("sample_time_s", s.sample_time_s, "Controller period Ts [s]; the models are "
                      "discretised at it", read_only=True, range=(1e-5, 10.0)),
        ParameterSpec("ambient_temperature_c", s.ambient_temperature_c, "Ambient temperature [degC]; the "
                      "thermal model's state is the temperature above it", read_only=True, range=(-50.0, 100.0)),
        ParameterSpec("solver", DEFAULT_SOLVER, f"QP back end: {', '.join(SOLVERS)}"),
        ParameterSpec("horizon", c.horizon, "Prediction horizon np [ticks]", range=(1, 200)),
        ParameterSpec("output_weight", c.output_weight, "Q = output_weight * Cd'Cd [1/m^2]", range=(1e-12, 1e12)),
        ParameterSpec("input_weight", c.input_weight, "R, weight of u^2 in the cost [1/V^2]", range=(1e-15, 1e6)),
        ParameterSpec("voltage_min_v", c.voltage_min_v, "Lower voltage limit, hard [V]", range=(-100.0, 0.0)),
        ParameterSpec("voltage_max_v", c.voltage_max_v, "Upper voltage limit, hard [V]", range=(0.0, 100.0)),
        ParameterSpec("temperature_min_c", limit(c.temperature_min_c), "Lower wire temperature limit [degC]; "
                      "NaN: none"),
        ParameterSpec("temperature_max_c", limit(c.temperature_max_c), "Upper wire temperature limit [degC]; "
                      "NaN: none"),
        ParameterSpec("power_min_w", limit(c.power_min_w), "Lower wire power limit [W]; NaN: none"),
        ParameterSpec("power_max_w", limit(c.power_max_w), "Upper wire power limit [W]; NaN: none"),
        ParameterSpec("soft_state_limits", c.soft_state_limits, "Thermal limits as soft constraints with an "
                      "exact penalty (true) or hard (false)"),
        ParameterSpec("soft_penalty", qp.slack_linear_weight, "Exact-penalty weight of a soft limit's excess, "
                      "per K or W, in the QP's normalised units", range=(1e-3, 1e12)),
        ParameterSpec("stale_after_ticks", safety.stale_after_ticks, "Measurements older than this many "
                      "periods give 0 V [ticks]", range=(1, 1000)),
        ParameterSpec("max_shifted_ticks", safety.max_shifted_ticks, "Solver failures in a row bridged by the "
                      "previous plan before 0 V [ticks]", range=(0, 100)),
        ParameterSpec("over_temperature_cutoff_c", math.nan, "Hard cutoff: 0 V above it until back below "
                      "the upper limit [degC]; NaN: upper limit + 5 K (80 degC without one)"),
        ParameterSpec("future_stamp_tolerance_ticks", safety.future_stamp_tolerance_ticks, "Readings stamped "
                      "further ahead of the node's clock than this many periods are refused [ticks]",
                      range=(1, 1000)),
        ParameterSpec("hard_voltage_limit_v", math.nan, "Hard ceiling of |voltage|, fixed at start: no live "
                      "change of the voltage limits can exceed it [V]; NaN: the starting limits",
                      read_only=True),
        ParameterSpec("hard_cutoff_c", math.nan, "Hard ceiling of the over-temperature cutoff, fixed at start "
                      "[degC]; NaN: the starting cutoff", read_only=True),
        ParameterSpec("hard_max_data_age_s", math.nan, "Hard ceiling of the data age, fixed at start: "
                      "stale_after_ticks * Ts can never exceed it [s]; NaN: the starting value", read_only=True),
        ParameterSpec("deflection_noise_m", estimator.deflection_noise_m, "Kalman filter: deflection sensor "
                      "noise, standard deviation [m]", range=(1e-12, 1.0)),
        ParameterSpec("process_noise_m_s", estimator.process_noise_m_s, "Kalman filter: tip velocity "
                      "disturbance per period, standard deviation [m/s]", range=(1e-12, 100.0)),
    ]


# Where the scenario and models come from, given the parameters' overrides of scenario values.
ScenarioSource = Callable[[Mapping[str, object]], tuple[Scenario, BeamModels]]


def config_from_parameters(values: Mapping[str, ParameterValue], ceilings: HardCeilings | None = None,
                           source: ScenarioSource | None = None) -> MpcConfig:
    """The controller configuration for these parameter values, within `ceilings` (None: those the
    values themselves set, for the configuration a node starts with); ConfigError names the parameter.
    The scenario is the one named by `scenario` and `model_file`, unless `source` gives it (a
    recorded run carries its own)."""

    def optional(name: str) -> float | None:
        value = float(values[name])
        return None if math.isnan(value) else value

    overrides: dict[str, object] = {}
    for name, key in SCENARIO_KEYS.items():
        overrides[key] = optional(name) if name in OPTIONAL_LIMITS else values[name]
    try:
        if source is None:
            loaded = load_scenario(str(values["scenario"]), overrides, str(values["model_file"]) or None)
            scenario, models = loaded.scenario, loaded.models
        else:
            scenario, models = source(overrides)
        config = MpcConfig(
            scenario=scenario,
            models=models,
            solver=str(values["solver"]),
            qp=QpSettings(slack_linear_weight=float(values["soft_penalty"])),
            estimator=EstimatorSettings(deflection_noise_m=float(values["deflection_noise_m"]),
                                        process_noise_m_s=float(values["process_noise_m_s"])),
            safety=SafetySettings(stale_after_ticks=int(values["stale_after_ticks"]),
                                  max_shifted_ticks=int(values["max_shifted_ticks"]),
                                  over_temperature_cutoff_c=optional("over_temperature_cutoff_c"),
                                  future_stamp_tolerance_ticks=int(values["future_stamp_tolerance_ticks"])),
        )
        if ceilings is None:
            ceilings = _starting_ceilings(config, {name: optional(name) for name in CEILINGS})
        return replace(config, ceilings=ceilings)
    except ConfigError as error:
        names = {scenario_key: name for name, scenario_key in SCENARIO_KEYS.items()}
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
    recorded.update({name: getattr(ceilings, attribute) for name, attribute in CEILINGS.items()})
    return json.dumps(recorded, sort_keys=True)


def config_from_settings_json(text: str, source: ScenarioSource) -> MpcConfig:
    """The configuration that a recorded mpc_settings message describes."""
    values = json.loads(text)
    ceilings = HardCeilings(**{attribute: float(values[name]) for name, attribute in CEILINGS.items()})
    return config_from_parameters(values, ceilings, source)


def _starting_ceilings(config: MpcConfig, given: Mapping[str, float | None]) -> HardCeilings:
    """The ceilings a node starts with: those given, and the starting configuration's own for the rest."""
    own = config.own_ceilings()
    chosen: dict[str, float] = {}
    for name, attribute in CEILINGS.items():
        value = given[name]
        chosen[attribute] = getattr(own, attribute) if value is None else value
    return HardCeilings(**chosen)


def _parameter_of(field: str) -> str:
    """The parameter behind a scenario or settings field ("controller.horizon" -> "horizon")."""
    names = {scenario_key: name for name, scenario_key in SCENARIO_KEYS.items()}
    return names.get(field, field)

"""One declaration per setting: a configuration dataclass field carries its description, unit,
range and whether it may change live. From it come the field's validation (`check_ranges`),
a node's parameter declarations and the parameter docs (`sma parameters`).

    horizon: int = setting(10, "Prediction horizon np", unit="ticks", low=1, high=200)

A field without a `setting` is internal: validated by its class, never a parameter.
"""

from __future__ import annotations

import dataclasses
import math
import typing
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import Any, TypeVar

from .errors import ConfigError

_KEY = "sma.setting"


@dataclass(frozen=True)
class Setting:
    """What a user is told about a setting, and the range it must keep."""

    description: str
    unit: str = ""  # SI, degC for temperatures; "" when it has none
    low: float | None = None  # inclusive bounds
    high: float | None = None
    read_only: bool = False  # fixed when a node starts
    parameter: str | None = None  # the node parameter's name, when it is not the field's

    @property
    def range(self) -> tuple[float, float] | None:
        if self.low is None or self.high is None:
            return None
        return self.low, self.high

    def text(self) -> str:
        """The description with its unit, as a parameter descriptor shows it."""
        return f"{self.description} [{self.unit}]" if self.unit else self.description


def setting(default: Any = dataclasses.MISSING, description: str = "", *, unit: str = "",
            low: float | None = None, high: float | None = None, read_only: bool = False,
            parameter: str | None = None) -> Any:
    """A dataclass field declared as a setting (see the module docstring)."""
    declared = Setting(description, unit, low, high, read_only, parameter)
    return dataclasses.field(default=default, metadata={_KEY: declared})


@dataclass(frozen=True)
class DeclaredSetting:
    field: str  # the dataclass field
    name: str  # the parameter's name
    setting: Setting
    optional: bool  # None allowed (a limit that can be off)
    kind: type  # float, int, bool or str


def declared_settings(cls: type) -> Iterator[DeclaredSetting]:
    """The settings a configuration dataclass declares, in field order."""
    hints = typing.get_type_hints(cls)
    for field in dataclasses.fields(cls):
        declared = field.metadata.get(_KEY)
        if declared is None:
            continue
        args = [a for a in typing.get_args(hints[field.name]) if a is not type(None)]
        optional = bool(args) and len(args) < len(typing.get_args(hints[field.name]))
        kind = args[0] if optional else hints[field.name]
        yield DeclaredSetting(field.name, declared.parameter or field.name, declared, optional, kind)


ParameterValue = bool | int | float | str


@dataclass(frozen=True)
class ParameterSpec:
    """A node parameter as it is declared: name, default, description, read-only, range."""

    name: str
    default: ParameterValue
    description: str
    read_only: bool = False
    range: tuple[float, float] | None = None  # inclusive bounds for a number


def parameter_spec(declared: DeclaredSetting, default: object) -> ParameterSpec:
    """The parameter of a declared setting, with `default` (None: off, declared as NaN)."""
    if default is None:  # ROS ranges cannot admit NaN: the setting's own check enforces its range
        return ParameterSpec(declared.name, math.nan, declared.setting.text(), declared.setting.read_only)
    assert isinstance(default, (bool, int, float, str))
    return ParameterSpec(declared.name, default, declared.setting.text(), declared.setting.read_only,
                         declared.setting.range)


def parameter_specs_of(config: object) -> list[ParameterSpec]:
    """The parameters of every declared setting of a configuration, its values as defaults."""
    return [parameter_spec(d, getattr(config, d.field)) for d in declared_settings(type(config))]


def parameter_value(declared: DeclaredSetting, values: Mapping[str, ParameterValue]) -> object:
    """A parameter's value as its setting takes it: NaN is "off" for one that can be off, and an
    integer given for a number is that number."""
    value = values[declared.name]
    if declared.optional and isinstance(value, float) and math.isnan(value):
        return None
    return declared.kind(value) if declared.kind in (int, float) else value


Options = TypeVar("Options")


def options_from_parameters(cls: type[Options], values: Mapping[str, ParameterValue]) -> Options:
    """The configuration `cls` from a node's parameter values (those of its declared settings; the
    others in `values` belong to someone else), validated by `cls` as it is built."""
    return cls(**{d.field: parameter_value(d, values) for d in declared_settings(cls)})


def check_ranges(config: object) -> None:
    """ConfigError, naming the setting, for one that is not finite or out of its range."""
    for declared in declared_settings(type(config)):
        value = getattr(config, declared.field)
        if value is None or isinstance(value, (bool, str)):
            continue
        if isinstance(value, float) and not math.isfinite(value):
            raise ConfigError(declared.name, f"must be finite, got {value}")
        low, high = declared.setting.low, declared.setting.high
        if (low is not None and value < low) or (high is not None and value > high):
            unit = f" {declared.setting.unit}" if declared.setting.unit else ""
            raise ConfigError(declared.name, f"must be {_bounds(low, high)}{unit}, got {value}")


def _bounds(low: float | None, high: float | None) -> str:
    if low is not None and high is not None:
        return f"{low:g} to {high:g}"
    return f">= {low:g}" if low is not None else f"<= {high:g}"

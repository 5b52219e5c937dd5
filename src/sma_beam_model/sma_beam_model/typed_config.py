"""Typed, validated configuration read from plain mappings (YAML, ROS parameters, --set).

A configuration is a frozen dataclass whose fields are float, int, bool, str, an Enum, a tuple
of floats, an optional of those, or a nested configuration dataclass. `from_mapping` refuses
unknown keys, missing required keys and values of the wrong type, naming the field; the
dataclass's own `__post_init__` then checks ranges and raises `ConfigError` the same way.
"""

from __future__ import annotations

import dataclasses
import enum
import math
import re
import types
import typing
from collections.abc import Callable, Mapping
from typing import Any, TypeVar

import yaml

from .errors import ConfigError

T = TypeVar("T")


def from_mapping(cls: type[T], data: object, path: str = "") -> T:
    """Build the configuration dataclass `cls` from `data`, validating every field."""
    if not isinstance(data, Mapping):
        raise ConfigError(path or cls.__name__, f"expected a mapping, got {type(data).__name__}")
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls)}  # type: ignore[arg-type]
    unknown = sorted(set(data) - set(fields))
    if unknown:
        raise ConfigError(_join(path, str(unknown[0])),
                          f"unknown key (known: {', '.join(sorted(fields))})")
    values: dict[str, Any] = {}
    for name, field in fields.items():
        where = _join(path, name)
        if name in data:
            values[name] = _convert(hints[name], data[name], where)
        elif field.default is dataclasses.MISSING and field.default_factory is dataclasses.MISSING:
            raise ConfigError(where, "missing")
    try:
        return cls(**values)
    except ConfigError as error:
        if path and not error.field.startswith(path):
            raise ConfigError(_join(path, error.field), error.problem) from None
        raise


def to_mapping(config: object) -> dict[str, Any]:
    """The plain (YAML-ready) mapping of a configuration dataclass."""
    result: dict[str, Any] = {}
    for field in dataclasses.fields(config):  # type: ignore[arg-type]
        value = getattr(config, field.name)
        if dataclasses.is_dataclass(value):
            value = to_mapping(value)
        elif isinstance(value, enum.Enum):
            value = value.value
        elif isinstance(value, tuple):
            value = list(value)
        result[field.name] = value
    return result


def with_overrides(config: T, overrides: Mapping[str, object]) -> T:
    """A copy of `config` with dotted-key overrides applied, validated like a fresh file."""
    data = to_mapping(config)
    for key, value in overrides.items():
        node = data
        parts = key.split(".")
        for depth, part in enumerate(parts[:-1]):
            child = node.get(part)
            if not isinstance(child, dict):
                raise ConfigError(".".join(parts[: depth + 1]), "is not a section that can hold keys")
            node = child
        if parts[-1] not in node:
            raise ConfigError(key, "unknown key")
        node[parts[-1]] = value
    return from_mapping(type(config), data)


_EXPONENT_NUMBER = re.compile(r"[-+]?\d+(\.\d*)?[eE][-+]?\d+")


def parse_assignment(text: str) -> tuple[str, object]:
    """Split a `key=value` override; the value is read as a YAML scalar or list."""
    key, sep, raw = text.partition("=")
    if not sep or not key:
        raise ConfigError(text, "expected key=value")
    try:
        value = yaml.safe_load(raw)
    except yaml.YAMLError as error:
        raise ConfigError(key.strip(), f"value is not valid YAML: {error}") from None
    # YAML 1.1 reads 1e-4 (no dot) as a string; on a command line it is the number it looks like.
    if isinstance(value, str) and _EXPONENT_NUMBER.fullmatch(value.strip()):
        value = float(value)
    return key.strip(), value


def require(condition: bool, field: str, problem: str) -> None:
    """Raise ConfigError(field, problem) unless `condition` holds."""
    if not condition:
        raise ConfigError(field, problem)


def _join(path: str, name: str) -> str:
    return f"{path}.{name}" if path else name


def _convert(hint: Any, value: object, where: str) -> Any:
    origin = typing.get_origin(hint)
    if origin in (typing.Union, types.UnionType):
        options = [arg for arg in typing.get_args(hint) if arg is not type(None)]
        if value is None:
            return None
        return _convert(options[0], value, where)
    if origin is tuple:
        if not isinstance(value, (list, tuple)):
            raise ConfigError(where, f"expected a list, got {value!r}")
        (item,) = {arg for arg in typing.get_args(hint) if arg is not Ellipsis}
        return tuple(_convert(item, v, f"{where}[{i}]") for i, v in enumerate(value))
    if dataclasses.is_dataclass(hint):
        return from_mapping(hint, value, where)  # type: ignore[arg-type]
    if isinstance(hint, type) and issubclass(hint, enum.Enum):
        try:
            return hint(value)
        except ValueError:
            choices = ", ".join(str(m.value) for m in hint)
            raise ConfigError(where, f"{value!r} is not one of: {choices}") from None
    if hint in _SCALARS:
        return _convert_scalar(hint, value, where)
    raise TypeError(f"{where}: unsupported configuration type {hint!r}")


# What each scalar type accepts (bool is an int to Python, never to a configuration) and the
# words its refusal uses.
_SCALARS: dict[Any, tuple[Callable[[object], bool], str]] = {
    bool: (lambda v: isinstance(v, bool), "true or false"),
    int: (lambda v: isinstance(v, int) and not isinstance(v, bool), "an integer"),
    float: (lambda v: isinstance(v, (int, float)) and not isinstance(v, bool), "a number"),
    str: (lambda v: isinstance(v, str), "a string"),
}


def _convert_scalar(hint: Any, value: Any, where: str) -> Any:
    accepts, expected = _SCALARS[hint]
    if not accepts(value):
        raise ConfigError(where, f"expected {expected}, got {value!r}")
    if hint is float:
        if math.isnan(value):
            raise ConfigError(where, "is NaN")
        return float(value)
    return value

"""Node parameters declared from their specs (`sma_beam_model.settings.ParameterSpec`): the one
place where a setting's description, range and read-only flag become a ParameterDescriptor, and
where a value of the wrong type or range from a parameter file becomes one line naming both."""

from __future__ import annotations

import re
import sys
from collections.abc import Iterable, Sequence

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, ParameterType
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.node import Node
from rclpy.parameter import Parameter

from sma_beam_model.errors import ConfigError
from sma_beam_model.settings import ParameterSpec, ParameterValue


class NodeConfigError(ConfigError):
    """A node refused its configuration (a parameter, a scenario or calibration file): what a host
    process composing the node catches; the node's own executable prints it in one line, exit 2."""

    def __init__(self, node: str, error: ConfigError) -> None:
        super().__init__(error.field, error.problem, error.source)
        self.node = node
        self.args = (f"{node}: {error}",)  # what str() gives: the node, then the field and problem


def descriptor(spec: ParameterSpec) -> ParameterDescriptor:
    """The ROS descriptor of a spec: description, read-only, and its range as the typed range."""
    described = ParameterDescriptor(name=spec.name, description=spec.description, read_only=spec.read_only)
    if spec.range is not None:
        low, high = spec.range
        if isinstance(spec.default, int) and not isinstance(spec.default, bool):
            described.type = ParameterType.PARAMETER_INTEGER
            described.integer_range = [IntegerRange(from_value=int(low), to_value=int(high))]
        else:
            described.type = ParameterType.PARAMETER_DOUBLE
            described.floating_point_range = [FloatingPointRange(from_value=float(low), to_value=float(high))]
    return described


# Upstream `ros2 param load` and `ros2 param set` read a number by str() then YAML (rclpy#1672): a
# dumped 5e-06, 1e-09 or nan arrives as the string "5e-06". A double parameter takes such a text.
_FLOAT_TEXT = re.compile(r"[-+]?(\d+\.?\d*(e[-+]?\d+)?|\.\d+(e[-+]?\d+)?|nan|inf|infinity)", re.IGNORECASE)


def accept_number_texts(node: Node) -> None:
    """From now on, a double parameter of `node` set as the text of a number (what `ros2 param
    load` makes of its own dump's 5e-06 or nan) takes that number; any other text is refused as
    before."""
    node.add_pre_set_parameters_callback(lambda parameters: _float_texts_as_doubles(node, parameters))


def _float_texts_as_doubles(node: Node, parameters: list[Parameter]) -> list[Parameter]:
    """A pre-set callback: each string that is a number, for a double parameter, as that double."""
    changed = []
    for parameter in parameters:
        if (parameter.type_ is Parameter.Type.STRING and node.has_parameter(parameter.name)
                and node.get_parameter(parameter.name).type_ is Parameter.Type.DOUBLE
                and _FLOAT_TEXT.fullmatch(parameter.value.strip())):
            parameter = Parameter(parameter.name, Parameter.Type.DOUBLE, float(parameter.value))
        changed.append(parameter)
    return changed


def declare(node: Node, specs: Iterable[ParameterSpec]) -> dict[str, ParameterValue]:
    """Declare every spec on `node`; the values it starts with (defaults, or from files and -p).
    ConfigError for a given value of the wrong type or out of range, naming the parameter and
    the parameter files the process was given."""
    values: dict[str, ParameterValue] = {}
    for spec in specs:
        try:
            values[spec.name] = node.declare_parameter(spec.name, spec.default, descriptor(spec)).value
        except InvalidParameterTypeException:
            raise ConfigError(spec.name, f"must be {_kind(spec.default)}{_given_by(sys.argv)}") from None
        except InvalidParameterValueException:
            assert spec.range is not None  # the only check a declaration makes of a value
            raise ConfigError(spec.name, f"must be within {spec.range[0]:g} .. {spec.range[1]:g}"
                                         f"{_given_by(sys.argv)}") from None
    return values


def _kind(default: ParameterValue) -> str:
    if isinstance(default, bool):
        return "true or false"
    if isinstance(default, float):
        return "a double (6.0, not 6)"
    return f"{'an integer' if isinstance(default, int) else 'a string'}"


def _given_by(arguments: Sequence[str]) -> str:
    """" (given by --params-file F, ...)" for the parameter files among a process's arguments."""
    files = [arguments[i + 1] for i, argument in enumerate(arguments[:-1]) if argument == "--params-file"]
    return f" (given by --params-file {', '.join(files)})" if files else " (as given)"

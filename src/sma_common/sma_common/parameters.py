"""Node parameters declared from their specs (`sma_beam_model.settings.ParameterSpec`): the one
place where a setting's description, range and read-only flag become a ParameterDescriptor."""

from __future__ import annotations

from collections.abc import Iterable

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, ParameterType
from rclpy.node import Node

from sma_beam_model.settings import ParameterSpec, ParameterValue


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


def declare(node: Node, specs: Iterable[ParameterSpec]) -> dict[str, ParameterValue]:
    """Declare every spec on `node`; the values it starts with (defaults, or from files and -p)."""
    values: dict[str, ParameterValue] = {}
    for spec in specs:
        values[spec.name] = node.declare_parameter(spec.name, spec.default, descriptor(spec)).value
    return values

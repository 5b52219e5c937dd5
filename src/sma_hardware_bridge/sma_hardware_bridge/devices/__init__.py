"""The device back ends, by name: `DEVICES` is what the bridge's `device` parameter accepts, its
docs and the CLI list. A back end's module (and its library: pyserial, nidaqmx) is imported only
when it is chosen; each module has `from_options(options, calibration) -> Device`."""

from __future__ import annotations

import importlib
from collections.abc import Callable
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from sma_hardware_bridge.calibration import Calibration
    from sma_hardware_bridge.devices.base import Device
    from sma_hardware_bridge.options import BridgeOptions

DeviceFactory = Callable[["BridgeOptions", "Calibration"], "Device"]


def _lazy(module: str) -> DeviceFactory:
    def make(options: BridgeOptions, calibration: Calibration) -> Device:
        device: Device = importlib.import_module(f"{__name__}.{module}").from_options(options, calibration)
        return device

    return make


DEVICES: dict[str, DeviceFactory] = {
    "udp": _lazy("udp"),
    "serial": _lazy("serial_line"),
    "nidaqmx": _lazy("daq"),
}


def make_device(options: BridgeOptions, calibration: Calibration) -> Device:
    """The back end `options.device` names (validated by BridgeOptions, and against the
    calibration by `check_against`)."""
    return DEVICES[options.device](options, calibration)

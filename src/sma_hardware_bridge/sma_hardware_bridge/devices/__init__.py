"""The device back ends, by name: `DEVICES` is what the bridge's `device` parameter accepts, its
docs and the CLI list. A back end's module (and its library: pyserial, nidaqmx) is imported only
when it is chosen (`backend`); each module has `from_options(options, calibration) -> Device`."""

from __future__ import annotations

import importlib
from types import ModuleType

_MODULES = {"udp": "udp", "serial": "serial_line", "nidaqmx": "daq"}  # name -> its module here
DEVICES = tuple(_MODULES)


def backend(name: str) -> ModuleType:
    """The module of the back end `name` (one of DEVICES), imported now."""
    return importlib.import_module(f"{__name__}.{_MODULES[name]}")

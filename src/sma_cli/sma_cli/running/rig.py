"""`sma run --rig`: which rig a run drives through the hardware bridge, and how to reach it. No ROS here.

- `virtual-udp`, `virtual-serial`: `sma run` starts the virtual rig with the run's scenario (its
  plant) on free loopback ports, or on a pseudo-terminal, and stops it after the scenario's duration;
- `udp://HOST:PORT`: a real-time target at HOST:PORT (commands go there; samples come to the
  bridge's udp_local_port, 5005 unless --set bridge parameters say otherwise);
- `serial:///dev/ttyX`: a rig on a serial line.
A real rig runs for the scenario's duration of wall time per phase, and needs its --calibration;
the virtual ones use the calibration the virtual rig ships with.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from urllib.parse import urlsplit

from sma_cli.errors import RunError

VIRTUAL = ("virtual-udp", "virtual-serial")
FORMS = "virtual-udp, virtual-serial, udp://HOST:PORT or serial:///dev/ttyX"


@dataclass(frozen=True)
class Rig:
    text: str  # as the user gave it (the report quotes it)
    link: str  # udp or serial: the bridge's device back end
    virtual: bool
    host: str = ""  # udp: the rig's address
    port: int = 0  # udp: the rig's port
    serial_port: str = ""  # serial: the device, once known (a virtual rig's pty is named when it starts)


def parse_rig(text: str) -> Rig:
    """The rig `--rig` names; RunError saying what is wrong otherwise."""
    if text in VIRTUAL:
        return Rig(text, text.removeprefix("virtual-"), virtual=True)
    parts = urlsplit(text)
    if parts.scheme == "udp":
        try:
            port = parts.port
        except ValueError:
            port = None
        if not parts.hostname or port is None or port == 0:
            raise RunError(f"--rig {text}: a UDP rig is udp://HOST:PORT, with a port from 1 to 65535")
        return Rig(text, "udp", virtual=False, host=parts.hostname, port=port)
    if parts.scheme == "serial":
        if not parts.path or parts.netloc:
            raise RunError(f"--rig {text}: a serial rig is serial:///dev/ttyX (three slashes, then the device)")
        return Rig(text, "serial", virtual=False, serial_port=parts.path)
    raise RunError(f"--rig {text!r}: not a rig; give {FORMS}")


def yaml_string(text: str) -> str:
    """`text` as a YAML string whatever it holds (a path with " #" or ": " is not YAML as it is):
    what `-p NAME:=VALUE` and a parameter file read as exactly `text`."""
    return json.dumps(text)


def bridge_device_parameters(rig: Rig, bridge_port: int | None = None) -> dict[str, str]:
    """The bridge's parameters that point it at the rig, as NAME -> YAML text (as `-p` takes them)."""
    if rig.link == "serial":
        return {"device": "serial", "serial_port": yaml_string(rig.serial_port)}
    local = {} if bridge_port is None else {"udp_local_host": "127.0.0.1", "udp_local_port": str(bridge_port)}
    return {"device": "udp", "udp_rig_host": rig.host, "udp_rig_port": str(rig.port), **local}


def check_calibration(rig: Rig, calibration: Path | None) -> None:
    if not rig.virtual and calibration is None:
        raise RunError(f"--rig {rig.text}: a real rig needs --calibration FILE (its channels' gains and offsets)")
    if calibration is not None and not calibration.is_file():
        raise RunError(f"--calibration {calibration}: no such file")

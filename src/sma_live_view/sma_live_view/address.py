"""Where the live view listens: HOST:PORT, on loopback unless the user says otherwise.

The Foxglove WebSocket protocol has no authentication: whoever reaches the port sees the whole
graph. So the live view binds to loopback by default, as the rest of the project keeps DDS on
loopback, and another interface only with an explicit allow_remote.
"""

from __future__ import annotations

import ipaddress
from typing import NamedTuple

from sma_beam_model.errors import ConfigError

DEFAULT_HOST, DEFAULT_PORT = "127.0.0.1", 8765


class Address(NamedTuple):
    host: str
    port: int

    def __str__(self) -> str:
        return f"[{self.host}]:{self.port}" if ":" in self.host else f"{self.host}:{self.port}"

    @property
    def url(self) -> str:
        return f"ws://{self}"


def parse_address(text: str, field: str = "--live") -> Address:
    """HOST:PORT, [IPv6]:PORT, HOST or :PORT (the missing part its default); ConfigError naming `field`."""
    if text.startswith("["):
        host, _, rest = text[1:].partition("]")
        port = rest.removeprefix(":") or str(DEFAULT_PORT)
    elif text.count(":") == 1:
        host, port = text.split(":")
    else:  # a host alone, or a bare IPv6 address
        host, port = text, str(DEFAULT_PORT)
    host = host or DEFAULT_HOST
    if not port.isdigit() or not 0 <= int(port) <= 65535:
        raise ConfigError(field, f"{text!r}: the port must be a number 0-65535 (0: any free port)")
    return Address(host, int(port))


def is_loopback(host: str) -> bool:
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False  # a host name: it may resolve to any interface


def check_bind(address: Address, allow_remote: bool, field: str = "host") -> None:
    """ConfigError for a non-loopback address without `allow_remote`."""
    if not allow_remote and not is_loopback(address.host):
        raise ConfigError(field, f"{address.host} is not a loopback address: the live view has no authentication and "
                                 "would show the whole graph to that network; allow it explicitly (allow_remote, "
                                 "or sma run --live-remote)")

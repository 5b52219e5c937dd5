"""The Foxglove WebSocket server of the live view (foxglove-sdk: the protocol foxglove_bridge
speaks, served from Rust threads of its own, so sending costs the caller a copy into a queue).

Each client has its own queue of at most `backlog` messages, and the oldest is dropped when it is
full: a slow or stalled client loses its own messages and costs the graph nothing. Nothing is
sent on a channel no client subscribed to.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import foxglove
from foxglove import Channel, Context, Schema

from sma_common.cdr import stamped_value
from sma_live_view.address import Address
from sma_live_view.forwarding import LIMITS_SCHEMA, LIMITS_TOPIC, WHOLE_ONLY, Decimator, ReferenceLines, decimated_topic
from sma_recording.bag_format import stamp_ns, typestore

SERVER_NAME = "sma-beam-mpc live view"


@dataclass
class _Served:
    """One graph topic: its whole channel and its decimated one (None: never decimated)."""

    name: str
    whole: Channel
    decimated: Channel | None
    kind: str  # its base name: tip_deflection, mpc_settings, ...


class LiveServer:
    """The channels and the server; `forward` is called with each message as the middleware gives it."""

    def __init__(self, address: Address, decimated_rate_hz: float, backlog: int) -> None:
        self._context = Context()
        self._server = foxglove.start_server(name=SERVER_NAME, host=address.host, port=address.port,
                                             context=self._context, message_backlog_size=backlog)
        self.address = Address(address.host, self._server.port)
        self._decimator = Decimator(decimated_rate_hz)
        self._limits = Channel(LIMITS_TOPIC, schema=LIMITS_SCHEMA, context=self._context)
        self._lines = ReferenceLines()
        self._last_deflection_ns = -1
        self.forwarded = 0  # messages sent whole to at least one client

    def add_topic(self, name: str, msgtype: str) -> _Served:
        """Serve the graph topic `name` (resolved, with its namespace) of type `msgtype`."""
        definition, _ = typestore().generate_msgdef(msgtype, ros_version=2)
        schema = Schema(name=msgtype, encoding="ros2msg", data=definition.encode())
        kind = name.rsplit("/", 1)[-1]

        def channel(topic: str) -> Channel:
            return Channel(topic, schema=schema, message_encoding="cdr", context=self._context)

        return _Served(name, channel(name), None if kind in WHOLE_ONLY else channel(decimated_topic(name)), kind)

    def forward(self, served: _Served, data: bytes) -> None:
        stamp = stamp_ns(data)
        if served.whole.has_sinks():
            served.whole.log(data, log_time=stamp)
            self.forwarded += 1
        if served.kind == "mpc_settings":
            self._take_settings(data)
        decimated = served.decimated is not None and self._decimator.keep(served.name, stamp)
        if decimated and served.decimated is not None and served.decimated.has_sinks():
            served.decimated.log(data, log_time=stamp)
        if served.kind == "tip_deflection":
            self._take_deflection(data, stamp, decimated)

    def _take_deflection(self, data: bytes, stamp: int, decimated: bool) -> None:
        if stamp < self._last_deflection_ns:
            self._lines.restart()  # a new run on the same graph
        self._last_deflection_ns = stamp
        if self._lines.settling_band_m is None and (value := stamped_value(data)) is not None:
            self._lines.take_deflection(value[2])
        if decimated and self._limits.has_sinks():
            self._limits.log(self._lines.message(), log_time=stamp)

    def _take_settings(self, data: bytes) -> None:
        message: Any = typestore().deserialize_cdr(data, "sma_interfaces/msg/ControllerSettings")
        self._lines.take_settings(message.parameters_json)

    def close(self) -> None:
        self._server.stop()

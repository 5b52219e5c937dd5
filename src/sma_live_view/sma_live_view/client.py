"""A minimal client of the Foxglove WebSocket protocol (public: foxglove/ws-protocol), with the
`websockets` package: connect, learn the channels, subscribe, read message frames. For tests and
`sma bench-live`; a user opens the live view in Foxglove itself."""

from __future__ import annotations

import asyncio
import json
import socket
from collections.abc import Collection
from dataclasses import dataclass
from typing import Any

import websockets
from websockets.typing import Subprotocol

SUBPROTOCOL = Subprotocol("foxglove.sdk.v1")
MESSAGE_DATA = 0x01  # server binary opcode: subscription id (u32 LE), log time (u64 LE, ns), payload
CONNECT_TIMEOUT_S = 60.0
# A stalled client's receive buffer (bytes): else the kernel's socket buffers (megabytes, autotuned)
# would hold seconds of the stream before the server's own queue for it filled.
STALLED_RECEIVE_BUFFER = 4096


@dataclass(frozen=True)
class Message:
    topic: str
    log_time_ns: int
    payload: bytes


class LiveClient:
    """A connected client subscribed to some topics; `channels` holds every advertised channel by topic."""

    def __init__(self, websocket: Any, channels: dict[str, dict[str, Any]], subscriptions: dict[int, str]) -> None:
        self.websocket = websocket
        self.channels = channels
        self._subscriptions = subscriptions

    async def next_message(self, timeout_s: float) -> Message | None:
        """The next message frame; None when none came within `timeout_s`."""
        while True:
            try:
                frame = await asyncio.wait_for(self.websocket.recv(), timeout_s)
            except TimeoutError:
                return None
            if isinstance(frame, bytes) and frame[0] == MESSAGE_DATA:
                topic = self._subscriptions[int.from_bytes(frame[1:5], "little")]
                return Message(topic, int.from_bytes(frame[5:13], "little"), frame[13:])

    async def close(self) -> None:
        await self.websocket.close()


async def connect(url: str, topics: Collection[str], receive_buffer: int | None = None) -> LiveClient:
    """Connect to ws://HOST:PORT and subscribe to `topics` once each is advertised.
    `receive_buffer` caps the socket's receive buffer (bytes), so a client that stops reading stalls
    the server's sends to it at once instead of after the kernel's megabytes."""
    host, port = url.removeprefix("ws://").rsplit(":", 1)
    sock = socket.socket(socket.AF_INET6 if host.startswith("[") else socket.AF_INET)
    if receive_buffer is not None:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, receive_buffer)  # before connect: not autotuned
    sock.setblocking(False)
    try:
        await asyncio.get_running_loop().sock_connect(sock, (host.strip("[]"), int(port)))
    except OSError:
        sock.close()
        raise
    websocket = await websockets.connect(url, sock=sock, subprotocols=[SUBPROTOCOL], max_size=None, max_queue=16)
    if json.loads(await websocket.recv())["op"] != "serverInfo":
        raise ConnectionError(f"{url} is not a Foxglove WebSocket server")
    channels: dict[str, dict[str, Any]] = {}
    while not set(topics) <= set(channels):
        message = json.loads(await asyncio.wait_for(websocket.recv(), CONNECT_TIMEOUT_S))
        if message["op"] == "advertise":
            channels |= {channel["topic"]: channel for channel in message["channels"]}
    subscriptions = dict(enumerate(topics, 1))
    await websocket.send(json.dumps({"op": "subscribe", "subscriptions": [
        {"id": index, "channelId": channels[topic]["id"]} for index, topic in subscriptions.items()]}))
    return LiveClient(websocket, channels, subscriptions)


def free_port() -> int:
    """A TCP port on 127.0.0.1 that nothing listens on now (for a view of one's own)."""
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])

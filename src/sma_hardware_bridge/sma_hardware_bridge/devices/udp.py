"""The `udp` back end: one datagram per frame, to and from a real-time target (docs/rig.md)."""

from __future__ import annotations

import math
import select
import socket
from typing import TYPE_CHECKING

from .base import DeviceError

if TYPE_CHECKING:
    from sma_hardware_bridge.calibration import Calibration
    from sma_hardware_bridge.options import BridgeOptions

RECEIVE_BUFFER_BYTES = 1 << 16  # larger than any frame: an oversized datagram is read whole, then refused


class UdpDevice:
    """Listens on `local_port` for the rig's samples; sends commands to `rig_host:rig_port`.
    Datagrams from any other address or port are not the rig's: they are dropped and counted.
    The socket is non-blocking, waited on with poll(): a wait costs two system calls and a look for
    a frame already there one, where a socket timeout costs three (timeout, poll, receive) on
    every read. A datagram the kernel has no room to send is lost, as on the wire (and counted)."""

    def __init__(self, local_host: str, local_port: int, rig_host: str, rig_port: int) -> None:
        self._local = (local_host, local_port)
        self._rig = (rig_host, rig_port)
        self._socket: socket.socket | None = None
        self._readable = select.poll()
        self.link_errors = 0  # datagrams from another address or port than the rig's

    def open(self) -> None:
        try:
            self._rig = (socket.gethostbyname(self._rig[0]), self._rig[1])
            self._socket = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            self._socket.bind(self._local)
            self._socket.setblocking(False)
            self._readable = select.poll()
            self._readable.register(self._socket, select.POLLIN)
        except OSError as error:
            self.close()
            raise DeviceError(f"udp: cannot listen on {self._local[0]}:{self._local[1]} for the rig "
                              f"{self._rig[0]}:{self._rig[1]}: {error}") from None

    @property
    def local_port(self) -> int:
        assert self._socket is not None
        return int(self._socket.getsockname()[1])

    def close(self) -> None:
        if self._socket is not None:
            self._socket.close()
            self._socket = None

    def receive(self, timeout_s: float) -> bytes | None:
        assert self._socket is not None, "receive on a closed device"
        if timeout_s > 0.0 and not self._readable.poll(math.ceil(timeout_s * 1e3)):
            return None
        try:
            data, sender = self._socket.recvfrom(RECEIVE_BUFFER_BYTES)
        except BlockingIOError:  # nothing there
            return None
        if sender[:2] != self._rig:
            self.link_errors += 1
            return None
        return data

    def send(self, frame: bytes) -> None:
        assert self._socket is not None, "send on a closed device"
        try:
            self._socket.sendto(frame, self._rig)
        except BlockingIOError:  # the next period's write repairs it; the rig's watchdog guards meanwhile
            self.link_errors += 1


def from_options(options: BridgeOptions, _calibration: Calibration) -> UdpDevice:
    return UdpDevice(options.udp_local_host, options.udp_local_port, options.udp_rig_host, options.udp_rig_port)


def free_udp_port() -> int:
    """A loopback UDP port nobody holds now (the virtual rig and the bridge each get one)."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])

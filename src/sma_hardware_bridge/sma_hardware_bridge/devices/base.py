"""What the bridge needs of a rig, whatever its link: one small interface, and its error.

A device delivers the rig's sample frames as they come (the rig's clock paces the loop) and
takes command frames. `receive` returns the bytes of one frame, or None when none came within the
timeout (0: only a frame already there); it never decodes: the bridge counts what is malformed.
"""

from __future__ import annotations

from typing import Protocol


class Device(Protocol):
    @property
    def link_errors(self) -> int:
        """What the link dropped: before it made a frame (datagrams from another host, serial bytes
        that failed framing or the CRC), or for want of room to send one."""
        ...

    def open(self) -> None: ...

    def close(self) -> None: ...

    def receive(self, timeout_s: float) -> bytes | None: ...

    def send(self, frame: bytes) -> None: ...


class DeviceError(OSError):
    """The device cannot be opened or used: the message says which and why."""

"""A rig's end of the bridge's link, scripted by a test: the test puts sealed sample frames in, the
bridge's `receive` takes them, and every authentic command frame the bridge writes is kept (with
its arrival time) as the rig would apply it. The rig's end of the session (`RigSession`) and
the command decoder come from the test, so that this package needs none of the packages it
tests."""

from __future__ import annotations

import queue
import time
from collections.abc import Callable
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from sma_hardware_bridge.protocol import CommandFrame, SampleFrame
    from sma_hardware_bridge.session import RigSession


class ScriptedDevice:
    def __init__(self, rig: RigSession, decode_command: Callable[[bytes], CommandFrame]) -> None:
        self.rig = rig
        self._decode_command = decode_command
        self.incoming: queue.Queue[bytes] = queue.Queue()
        self.written: list[CommandFrame] = []
        self.written_at: list[float] = []  # monotonic [s], as each command came
        self.opened = False
        self.link_errors = 0
        self.frames_to_lose = 0  # the next this many command frames never reach the device
        self.lost: list[CommandFrame] = []

    def open(self) -> None:
        self.opened = True

    def close(self) -> None:
        self.opened = False

    def receive(self, timeout_s: float) -> bytes | None:
        try:
            return self.incoming.get(timeout=timeout_s) if timeout_s > 0 else self.incoming.get_nowait()
        except queue.Empty:
            return None

    def send(self, frame: bytes) -> None:
        if self.frames_to_lose and frame[:4] == b"SMAC":
            self.frames_to_lose -= 1
            self.lost.append(self._decode_command(frame))
            return
        ack, command = self.rig.take(frame, time.monotonic())
        if ack is not None:
            self.incoming.put(ack)
        if command is not None:
            self.written.append(command)
            self.written_at.append(time.monotonic())

    def sample(self, frame: SampleFrame) -> None:
        """The rig sends `frame`, sealed in its session (without a session, nothing: as a rig does)."""
        sealed = self.rig.seal_sample(frame, time.monotonic())
        if sealed is not None:
            self.incoming.put(sealed)

    @property
    def output_v(self) -> float | None:
        return self.written[-1].output_v if self.written else None

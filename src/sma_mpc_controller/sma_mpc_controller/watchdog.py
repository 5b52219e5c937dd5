"""A command watchdog on a thread of its own. No ROS here.

The executor that publishes the MPC's commands is the very thing a flood or a stall blocks, so the
timer that catches it cannot be one of its own: this thread calls `trip()` whenever `feed()` has
not been called for `timeout_s` of wall time, and then again every `timeout_s` until it is;
`trips` counts the calls on which `trip()` acted (it returns whether it did). It runs
only in real time: in lockstep, sim time stands still while the simulator waits, and a command
from here would break determinism.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable


class CommandWatchdog:
    def __init__(self, timeout_s: float, trip: Callable[[], bool]) -> None:
        self._timeout_s = timeout_s
        self._trip = trip
        self._fed = time.monotonic()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self.trips = 0

    def feed(self) -> None:
        """A command went out."""
        self._fed = time.monotonic()

    def start(self) -> None:
        self.stop()
        self._stop.clear()
        self.feed()
        self._thread = threading.Thread(target=self._watch, name="command-watchdog", daemon=True)
        self._thread.start()

    def stop(self) -> None:
        if self._thread is not None:
            self._stop.set()
            self._thread.join()
            self._thread = None

    def _watch(self) -> None:
        while not self._stop.wait(max(self._fed + self._timeout_s - time.monotonic(), 0.0)):
            if time.monotonic() - self._fed >= self._timeout_s:
                self.trips += self._trip()
                self.feed()

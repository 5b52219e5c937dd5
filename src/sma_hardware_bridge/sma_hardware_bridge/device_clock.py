"""The rig's sample times on the host's clock. No ROS here.

Samples are stamped with the device's sample time, mapped to host time by the offset host - device
seen with the least delay: the smallest (receipt - device time) over a sliding window of samples.
So stamps are never later than their receipt, follow the rig's own timing (no host jitter), and
a slow drift between the two clocks is followed within a window.
"""

from __future__ import annotations

import math

WINDOW_SAMPLES = 1000


class DeviceClock:
    def __init__(self, window: int = WINDOW_SAMPLES) -> None:
        self._window = window
        self.reset()

    def reset(self) -> None:
        self._count = 0
        self._current_min = math.inf  # over the samples of the window being filled
        self._previous_min = math.inf  # over the window before it

    def host_time_ns(self, device_time_ns: int, received_ns: int) -> int:
        self._current_min = min(self._current_min, received_ns - device_time_ns)
        self._count += 1
        if self._count >= self._window:
            self._previous_min, self._current_min, self._count = self._current_min, math.inf, 0
        return device_time_ns + int(min(self._current_min, self._previous_min))

"""Warnings that may repeat at a loop's rate, throttled before they reach rclpy's logger.

rclpy decides `throttle_duration_sec` only after the logger has found its caller in the source
(`inspect.getframeinfo`, which reads the file): a throttled call that prints nothing costs
hundreds of times a disabled debug message. A warning called on every sample of a 1 kHz loop in
trouble (stale samples, a watchdog tripping) thus took much of a core at the moment the loop had
least of it (docs/performance.md, "Messages and bytes").
"""

from __future__ import annotations

import math
import time

LOG_PERIOD_S = 1.0


class LogThrottle:
    """At most one message of each kind per `period_s`, decided with one clock read."""

    def __init__(self, period_s: float = LOG_PERIOD_S) -> None:
        self._period_s = period_s
        self._next_s: dict[str, float] = {}

    def allows(self, kind: str) -> bool:
        """Whether a message of `kind` may go out now (and if so, none of it for `period_s`)."""
        now = time.monotonic()
        if now < self._next_s.get(kind, -math.inf):
            return False
        self._next_s[kind] = now + self._period_s
        return True

"""LogThrottle: one message of each kind per period, on the monotonic clock (its cost against
rclpy's own throttle is in the module's docstring, measured, not asserted)."""

from sma_common import log_throttle
from sma_common.log_throttle import LogThrottle


def test_one_message_of_each_kind_per_period(monkeypatch):
    now = [100.0]
    monkeypatch.setattr(log_throttle.time, "monotonic", lambda: now[0])
    throttle = LogThrottle(period_s=1.0)
    assert throttle.allows("stale")
    assert not throttle.allows("stale")
    now[0] = 100.5
    assert throttle.allows("watchdog")  # another kind: a period of its own
    now[0] = 100.999
    assert not throttle.allows("stale")
    now[0] = 101.0
    assert throttle.allows("stale")
    assert not throttle.allows("watchdog")
    now[0] = 101.5
    assert throttle.allows("watchdog")

"""The command watchdog: it trips when nothing feeds it, and not while something does."""

import threading
import time

from sma_mpc_controller.watchdog import CommandWatchdog

TIMEOUT_S = 60.0


def test_it_trips_when_no_command_goes_out_and_again_after_each_timeout():
    tripped = threading.Semaphore(0)

    def trip():
        tripped.release()
        return True

    watchdog = CommandWatchdog(0.05, trip)
    watchdog.start()
    try:
        assert tripped.acquire(timeout=TIMEOUT_S)
        assert tripped.acquire(timeout=TIMEOUT_S)  # still silent: again
    finally:
        watchdog.stop()
    assert watchdog.trips >= 2


def test_it_counts_only_the_trips_that_acted():
    calls = threading.Semaphore(0)
    acted = iter([False, False, True])

    def trip():
        calls.release()
        return next(acted, False)

    watchdog = CommandWatchdog(0.02, trip)
    watchdog.start()
    try:
        for _ in range(4):
            assert calls.acquire(timeout=TIMEOUT_S)
    finally:
        watchdog.stop()
    assert watchdog.trips == 1


def test_it_stays_quiet_while_fed_and_stops_with_its_thread():
    watchdog = CommandWatchdog(2.0, lambda: True)
    watchdog.start()
    for _ in range(50):  # 0.5 s of commands every 10 ms, far inside the 2 s timeout
        watchdog.feed()
        time.sleep(0.01)
    watchdog.stop()
    assert watchdog.trips == 0
    assert not any(t.name == "command-watchdog" for t in threading.enumerate())

"""Each shield trip forced through the hardware bridge and the virtual rig (over UDP) by a
misbehaving command publisher: the bridge counts it and the device gets 0 V within the periods
the shield promises (`sma bench-shield`, which also prints the figures)."""

import json
import math

from conftest import sma

from sma_bringup.shield_bench import TRIPS

WITHIN_PERIODS = 5  # at Ts = 10 ms: the command trips act at once, the watchdog at its next sample


def test_every_shield_trip_gives_zero_at_the_device_within_its_periods(ros_env):
    result = sma("bench-shield", "--scenario", "paper-simulation", "--json", env=ros_env)
    assert result.returncode == 0, result.stdout + result.stderr
    rows = {row["trip"]: row for row in json.loads(result.stdout)}
    assert set(rows) == set(TRIPS)
    for trip, row in rows.items():
        assert trip in row["counted"], row
        assert math.isfinite(row["delay_s"]) and row["periods"] <= WITHIN_PERIODS, row

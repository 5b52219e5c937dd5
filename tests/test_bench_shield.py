"""Each shield trip forced through the hardware bridge and the virtual rig (over UDP) by a
misbehaving command publisher: the bridge counts it and the device gets 0 V within the periods
the shield promises (`sma bench-shield`, which also prints the figures)."""

import json
import math

from conftest import sma

from sma_benchmarks.shield import BELOW, TRIPS

WITHIN_PERIODS = 5  # at Ts = 10 ms: the command trips act at once, the watchdog at its next sample
HOST_DEATH_PERIODS = 3 + 2  # the rig's watchdog (3 periods), seen at its next sample, and the last command's period
CUTOFF_C = 60.0  # the bridge's wire model's cutoff


def test_every_shield_trip_gives_zero_at_the_device_within_its_periods(ros_env):
    result = sma("bench-shield", "--scenario", "physical-simulation", "--json", env=ros_env)
    assert result.returncode == 0, result.stdout + result.stderr
    rows = {row["trip"]: row for row in json.loads(result.stdout)}
    assert set(rows) == set(TRIPS) | set(BELOW) | {"STUCK_SENSOR"}  # physical-simulation's wire is Joule-heated
    for trip in TRIPS:
        row = rows[trip]
        assert trip in row["counted"], row
        assert math.isfinite(row["delay_s"]) and row["periods"] <= WITHIN_PERIODS, row
    # Below the controller: a second command source (its discovery takes the graph's time), a
    # forged frame the rig never applies, the host's death caught by the rig's own watchdog.
    assert "SEVERAL_SOURCES" in rows["SEVERAL_SOURCES"]["counted"] and rows["SEVERAL_SOURCES"]["delay_s"] < 2.0
    assert rows["FORGED_FRAME"]["note"] == "dropped by the rig, never applied" and not rows["FORGED_FRAME"]["counted"]
    assert rows["HOST_DEATH"]["periods"] <= HOST_DEATH_PERIODS, rows["HOST_DEATH"]
    # A channel stuck at 50 degC while the wire heats: the wire model, not the channel, gives 0 V,
    # before the true wire (the rig's plant) passes the cutoff + 2 K.
    stuck = rows["STUCK_SENSOR"]
    assert {"MODEL_OVER_TEMPERATURE", "SENSOR_DISAGREES"} & set(stuck["counted"]), stuck
    assert "OVER_TEMPERATURE" not in stuck["counted"] and math.isfinite(stuck["delay_s"]), stuck
    assert stuck["peak_c"] <= CUTOFF_C + 2.0, stuck

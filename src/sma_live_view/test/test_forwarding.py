"""What the live view serves: decimated copies at their rate, and the reference lines."""

import itertools
import json
import math

import pytest

from sma_live_view.forwarding import DECIMATED_PREFIX, SERVED_TOPICS, Decimator, ReferenceLines, decimated_topic

MS = 1_000_000  # ns


def test_decimation_keeps_one_message_per_period_of_the_stamps():
    decimator = Decimator(50.0)
    kept = [stamp for stamp in range(0, 1000 * MS, MS) if decimator.keep("/tip_deflection", stamp)]
    assert len(kept) == 50
    assert all(b - a == 20 * MS for a, b in itertools.pairwise(kept))


def test_decimation_is_per_topic_and_starts_again_when_the_stamps_go_back():
    decimator = Decimator(10.0)
    assert decimator.keep("/a", 500 * MS) and decimator.keep("/b", 500 * MS)
    assert not decimator.keep("/a", 550 * MS)
    assert decimator.keep("/a", 0)  # a new run on the same graph
    assert not decimator.keep("/a", 50 * MS) and decimator.keep("/a", 100 * MS)


def test_a_rate_that_is_not_positive_is_refused():
    with pytest.raises(ValueError, match="decimated_rate_hz must be positive"):
        Decimator(0.0)


def test_the_decimated_topic_keeps_the_namespace():
    assert decimated_topic("/beam2/tip_deflection") == f"{DECIMATED_PREFIX}/beam2/tip_deflection"


def test_every_stream_is_served_but_the_clock():
    assert "/clock" not in SERVED_TOPICS
    assert {"tip_deflection", "wire_temperature", "wire_power", "voltage_command", "mpc_diagnostics",
            "mpc_settings", "shield_status"} <= set(SERVED_TOPICS)


def test_the_lines_come_from_the_first_deflection_and_the_settings():
    lines = ReferenceLines()
    assert lines.message() == {}
    lines.take_deflection(-2e-3)
    lines.take_deflection(1e-3)  # only the first sets the band
    lines.take_settings(json.dumps({"voltage_min_v": -8.0, "voltage_max_v": 8.0, "temperature_min_c": math.nan,
                                    "temperature_max_c": 55.0, "hard_cutoff_c": 60.0, "horizon": 10}))
    assert lines.message() == {"settling_band_upper_m": pytest.approx(1e-4),
                               "settling_band_lower_m": pytest.approx(-1e-4), "voltage_min_v": -8.0,
                               "voltage_max_v": 8.0, "temperature_max_c": 55.0, "cutoff_c": 60.0}
    lines.restart()
    assert "settling_band_upper_m" not in lines.message() and lines.message()["cutoff_c"] == 60.0

"""The run report counts a lost tail: sequence numbers cannot show it, the number of ticks can."""

import dataclasses
from pathlib import Path

from sma_cli.reporting.report import compute_report, messages_lost_at_end
from sma_recording.bag_format import CLOSED, OPEN
from sma_recording.reader import read_run

BAGS = Path(__file__).resolve().parents[3] / "bags" / "paper-simulation"


def test_a_complete_reference_run_lost_nothing():
    closed, opened = read_run(BAGS / CLOSED), read_run(BAGS / OPEN)
    report = compute_report(closed, opened)
    assert report["messages_lost_at_end"] == {} and report["dropped_messages"] == 0


def test_a_missing_tail_is_counted_as_dropped():
    closed, opened = read_run(BAGS / CLOSED), read_run(BAGS / OPEN)
    # What a recorder that stopped 25 samples early would have received; nothing after the gap,
    # so its sequence-number count of drops stays 0.
    short = {topic: dict(count, received=count["received"] - (25 if topic == "/tip_deflection" else 0))
             for topic, count in closed.recorder.items()}
    assert all(count["dropped"] == 0 for count in short.values())
    report = compute_report(dataclasses.replace(closed, recorder=short), opened)
    assert report["messages_lost_at_end"] == {CLOSED: {"/tip_deflection": 25}}
    assert report["dropped_messages"] == 25


def test_in_real_time_the_controllers_answers_are_not_expected_one_per_tick():
    closed = read_run(BAGS / CLOSED)
    without_clock = {topic: count for topic, count in closed.recorder.items() if topic != "/clock"}
    fewer_answers = {topic: dict(count, received=count["received"] - (3 if topic == "/mpc_diagnostics" else 0))
                     for topic, count in without_clock.items()}
    assert messages_lost_at_end(dataclasses.replace(closed, recorder=fewer_answers), 3000) == {}

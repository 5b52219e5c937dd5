"""The run report counts a lost tail: sequence numbers cannot show it; what the nodes say they
published can, and for a bag without their counts, the number of ticks."""

import dataclasses
import json
from pathlib import Path

import numpy as np

from sma_cli.reporting.report import (
    _fallbacks_after_the_samples,
    compute_report,
    messages_lost_at_end,
    published_counts_path,
)
from sma_recording.bag_format import CLOSED, OPEN
from sma_recording.reader import Series, read_run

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


def write_counts(run_dir, phase, node, counts):
    path = published_counts_path(run_dir, phase, node)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(counts))


def test_the_nodes_own_counts_show_a_tail_the_ticks_cannot(tmp_path):
    """In real time the controller's answers are not one per tick, so a lost tail of commands and
    diagnostics shows only against what the MPC says it published; each topic is held to its own."""
    closed, opened = read_run(BAGS / CLOSED), read_run(BAGS / OPEN)
    held = closed.message_counts
    write_counts(tmp_path, CLOSED, "mpc_node", {"/voltage_command": held["/voltage_command"] + 7,
                                                 "/mpc_diagnostics": held["/mpc_diagnostics"],
                                                 "/mpc_settings": held["/mpc_settings"]})
    write_counts(tmp_path, CLOSED, "plant_sim", {topic: held[topic] for topic in
                                                  ("/clock", "/tip_deflection", "/wire_temperature", "/wire_power")})
    write_counts(tmp_path, OPEN, "plant_sim", {topic: opened.message_counts[topic] + 1 for topic in opened.recorder})
    report = compute_report(closed, opened, tmp_path)
    assert report["messages_lost_at_end"] == {CLOSED: {"/voltage_command": 7},
                                              OPEN: {topic: 1 for topic in opened.recorder}}
    assert report["dropped_messages"] == 7 + len(opened.recorder)


def test_with_the_nodes_counts_a_bag_holding_all_they_published_lost_nothing(tmp_path):
    closed, opened = read_run(BAGS / CLOSED), read_run(BAGS / OPEN)
    for phase, bag in ((CLOSED, closed), (OPEN, opened)):
        write_counts(tmp_path, phase, "all", dict(bag.message_counts))
    report = compute_report(closed, opened, tmp_path)
    assert report["messages_lost_at_end"] == {} and report["dropped_messages"] == 0


def test_fallbacks_after_the_last_sample_are_told_apart_from_those_of_the_loop():
    """A silence tick repeats the stamp of the newest sample it answers: a fallback mid-run (one
    on a new sample, one on a repeated stamp) is the loop's; those after the last new sample are
    the plant having stopped."""
    stamps = np.array([1, 2, 2, 3, 4, 4, 4])
    made_up = Series(stamps, {"fallback_active": np.array([False, True, True, False, False, True, True])})
    assert _fallbacks_after_the_samples(made_up) == 2
    assert _fallbacks_after_the_samples(dataclasses.replace(made_up, stamp_ns=np.arange(7))) == 0
    report = compute_report(read_run(BAGS / CLOSED), read_run(BAGS / OPEN))
    assert report["fallback_ticks_after_the_samples"] == 0  # lockstep: every tick answers a new sample

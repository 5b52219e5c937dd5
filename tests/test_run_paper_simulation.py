"""`sma run paper-simulation` end to end: bags, counts, no drops, the report against the bags."""

import json

import numpy as np
import pytest
import yaml
from rosbags.rosbag2 import Reader

from sma_recording.bag_format import CLOSED, OPEN, typestore

TICKS = 3000


def read_bag(path):
    """Every message of a bag, deserialised with rosbags: topic -> list of (bag time, message)."""
    store, messages = typestore(), {}
    with Reader(path) as reader:
        for connection, timestamp, raw in reader.messages():
            messages.setdefault(connection.topic, []).append(
                (timestamp, store.deserialize_cdr(raw, connection.msgtype)))
    return messages


@pytest.fixture(scope="module")
def bags(paper_simulation_run):
    return {phase: read_bag(paper_simulation_run / phase) for phase in (CLOSED, OPEN)}


@pytest.fixture(scope="module")
def report(paper_simulation_run):
    return json.loads((paper_simulation_run / "report.json").read_text())


def test_run_writes_both_bags_the_report_and_a_summary(paper_simulation_run):
    for phase in (CLOSED, OPEN):
        metadata = yaml.safe_load((paper_simulation_run / phase / "metadata.yaml").read_text())
        assert metadata["rosbag2_bagfile_information"]["storage_identifier"] == "mcap"
        assert list((paper_simulation_run / phase).glob("*.mcap"))
    assert (paper_simulation_run / "report.png").stat().st_size > 10_000
    summary = (paper_simulation_run / "stdout.txt").read_text()
    assert "settling time" in summary and "messages dropped: 0" in summary


def test_message_counts_match_the_ticks(bags):
    closed = {topic: len(messages) for topic, messages in bags[CLOSED].items()}
    # One command per tick, and the MPC's 0 V when it was stopped; its settings once (no change).
    # The simulated amplifier's status once, when the run was done (no trip on the way).
    assert closed == {"/tip_deflection": TICKS, "/wire_temperature": TICKS, "/wire_power": TICKS,
                      "/mpc_diagnostics": TICKS, "/clock": TICKS, "/voltage_command": TICKS + 1,
                      "/mpc_settings": 1, "/shield_status": 1}
    assert bags[CLOSED]["/voltage_command"][-1][1].voltage == 0.0
    status = bags[CLOSED]["/shield_status"][-1][1]
    assert status.samples == TICKS and not any(status.trips) and status.last_trip_name == "NONE"
    opened = {topic: len(messages) for topic, messages in bags[OPEN].items()}
    assert opened == {**{topic: TICKS for topic in ("/tip_deflection", "/wire_temperature", "/wire_power", "/clock")},
                      "/shield_status": 1}


def test_no_message_was_dropped(paper_simulation_run, report):
    assert report["dropped_messages"] == 0
    for phase in (CLOSED, OPEN):
        metadata = yaml.safe_load((paper_simulation_run / phase / "metadata.yaml").read_text())
        counts = json.loads(metadata["rosbag2_bagfile_information"]["custom_data"]["sma.recorder"])
        assert all(c["dropped"] == 0 for c in counts.values())
        assert counts["/tip_deflection"]["received"] == TICKS


def test_every_command_answers_its_measurement(bags):
    measured = [msg.header.stamp for _, msg in bags[CLOSED]["/tip_deflection"]]
    answered = [msg.header.stamp for _, msg in bags[CLOSED]["/voltage_command"][:-1]]
    assert answered == measured


def recompute(bags, phase, ts):
    y = np.array([msg.deflection for _, msg in bags[phase]["/tip_deflection"]])
    t = np.arange(y.size) * ts
    beyond = np.nonzero(np.abs(y) > 0.05 * abs(y[0]))[0]
    return t[beyond[-1]], np.abs(y).sum() * ts


def test_report_figures_agree_with_a_recomputation_from_the_bags(bags, report):
    ts = report["Ts"]
    for phase in (CLOSED, OPEN):
        settling, iae = recompute(bags, phase, ts)
        assert report[phase]["settling_time_5pct_s"] == pytest.approx(settling)
        assert report[phase]["iae"] == pytest.approx(iae)
    assert report["iae_ratio"] == pytest.approx(report[CLOSED]["iae"] / report[OPEN]["iae"])
    voltages = [msg.voltage for _, msg in bags[CLOSED]["/voltage_command"]]
    assert report["max_abs_voltage_v"] == pytest.approx(max(abs(v) for v in voltages))
    temperatures = [msg.temperature for _, msg in bags[CLOSED]["/wire_temperature"]]
    assert report["temperature_c"] == pytest.approx({"min": min(temperatures), "max": max(temperatures)})
    below = sum(max(50.0 - t, 0.0) for t in temperatures) * ts
    assert report["constraint_violation"]["temperature_lower_k_s"] == pytest.approx(below)
    diagnostics = [msg for _, msg in bags[CLOSED]["/mpc_diagnostics"]]
    assert report["solver"]["name"] == "daqp"
    assert report["solver"]["status_counts"] == {"SOLVED": sum(d.status_name == "SOLVED" for d in diagnostics)}
    assert report["fallback_ticks"] == sum(d.fallback_active for d in diagnostics)
    assert report["ticks"] == TICKS and report["messages"][CLOSED]["/voltage_command"] == TICKS + 1


def test_closed_loop_settles_faster_than_open_loop(report):
    assert report[CLOSED]["settling_time_5pct_s"] < report[OPEN]["settling_time_5pct_s"]
    assert report["iae_ratio"] < 1.0
    assert report["max_abs_voltage_v"] == pytest.approx(8.0)


def test_sma_report_recomputes_the_same_report_from_the_bags(paper_simulation_run, report, ros_env, tmp_path):
    import shutil

    from conftest import sma

    copy = tmp_path / "copy"
    for phase in (CLOSED, OPEN):
        shutil.copytree(paper_simulation_run / phase, copy / phase)
    result = sma("report", str(copy), "--json", env=ros_env)
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout) == report
    assert (copy / "report.png").is_file()


def test_a_real_time_run_reports_its_timing(ros_env, tmp_path):
    """report.json and the summary carry the command latency, late commands and the plant timer's
    jitter (figures, not asserted bounds: timing belongs to benchmarks)."""
    from conftest import sma

    out = tmp_path / "realtime"
    result = sma("run", "paper-simulation", "--realtime", "--set", "duration_s=2.0", "--out", str(out), env=ros_env)
    assert result.returncode == 0, result.stdout + result.stderr
    realtime = json.loads((out / "report.json").read_text())["realtime"]
    assert realtime["mode"] == "realtime" and realtime["ticks_done"] == 200
    assert realtime["command_latency_us"]["count"] >= 190 and realtime["late_commands"] >= 0
    assert set(realtime["plant_period_jitter_us"]) == {"median", "p99", "max"}
    assert "command latency: median" in result.stdout and "plant timer jitter" in result.stdout


def test_bags_record_each_topics_offered_qos_and_type_hash(paper_simulation_run):
    """As rosbag2 Jazzy records them (metadata.yaml and the MCAP channels), read back independently."""
    from mcap.reader import make_reader

    bag = paper_simulation_run / CLOSED
    metadata = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    for entry in metadata["topics_with_message_count"]:
        topic = entry["topic_metadata"]
        (profile,) = topic["offered_qos_profiles"]  # rosbag2 format 9: a list
        durability = "transient_local" if topic["name"] == "/mpc_settings" else "volatile"
        assert (profile["reliability"], profile["durability"]) == ("reliable", durability), topic["name"]
        assert topic["type_description_hash"].startswith("RIHS01_")
    with (bag / f"{CLOSED}.mcap").open("rb") as stream:
        channels = make_reader(stream).get_summary().channels.values()
        assert all(yaml.safe_load(c.metadata["offered_qos_profiles"]) for c in channels)


def test_a_floor_out_of_reach_is_said_in_the_diagnostics_and_the_report(ros_env, tmp_path):
    """A wire that cools 30 % faster than eq. 5: the floor yields, the MPC damps, the run says so."""
    from conftest import sma

    out = tmp_path / "faster-cooling"
    faster = [a for wire in ("positive", "negative") for a in ("--set", f"plant.mismatch.{wire}_wire.cooling=0.3")]
    result = sma("run", "paper-simulation", *faster, "--out", str(out), env=ros_env)
    assert result.returncode == 0, result.stderr
    report = json.loads((out / "report.json").read_text())
    assert report["floor_yielded_ticks"] > 1500 and "the temperature floor out of reach" in result.stdout
    assert report[CLOSED]["settling_time_5pct_s"] < 16.0 and report["iae_ratio"] < 0.85

"""The physical plant (Joule heating u^2/R through the rectifier, 58 W at 8 V): the eq. 5 controller,
whose model bounds the power by 1 W, is held near its cutoff by its safety layer; the controller on
the Joule model (physical-simulation) keeps both wires in the band itself."""

import json

import numpy as np
from conftest import sma
from rosbags.rosbag2 import Reader

from sma_cli.reporting.wire_temperatures import wire_temperatures_c
from sma_interfaces.msg import ShieldStatus
from sma_recording.bag_format import typestore
from sma_recording.reader import read_run

CUTOFF_C = 60.0  # paper-simulation: upper limit 55 degC + 5 K
RELEASE_C = 55.0


def test_over_temperature_cutoff_holds_the_physical_wire(ros_env, tmp_path):
    """The MPC's own cutoff, alone: the amplifier's wire model (which would trip first) is off."""
    out = tmp_path / "physical"
    result = sma("run", "paper-simulation", "--set", "plant.kind=physical", "--set", "plant.wire_guard=false",
                 "--set", "duration_s=5.0", "--out", str(out), env=ros_env)
    assert result.returncode == 0, result.stderr
    report = json.loads((out / "report.json").read_text())
    assert report["temperature_c"]["max"] < CUTOFF_C + 1.0  # one period of 58 W past the cutoff at most
    store, temperature, zero_for_heat = typestore(), None, []
    with Reader(out / "closed_loop") as reader:
        for connection, _, raw in reader.messages():
            msg = store.deserialize_cdr(raw, connection.msgtype)
            if connection.topic == "/wire_temperature":
                temperature = msg.temperature
            elif connection.topic == "/mpc_diagnostics" and msg.safety_action == msg.SAFETY_ZERO_OVER_TEMPERATURE:
                zero_for_heat.append((temperature, msg.voltage))
    assert zero_for_heat, "the cutoff never acted"
    assert all(voltage == 0.0 for _, voltage in zero_for_heat)
    assert all(t >= RELEASE_C for t, _ in zero_for_heat)  # latched only until back below the limit


def test_the_joule_model_in_the_mpc_keeps_both_wires_in_the_band_and_the_report_shows_each(ros_env, tmp_path):
    out = tmp_path / "joule"
    result = sma("run", "physical-simulation", "--set", "duration_s=5.0", "--out", str(out), env=ros_env)
    assert result.returncode == 0, result.stderr
    assert "positive wire (from the voltage applied)" in result.stdout
    report = json.loads((out / "report.json").read_text())
    assert report["fallback_ticks"] == 0 and report["solver"]["status_counts"] == {"SOLVED": 500}
    for wire in ("positive", "negative"):
        extent = report["wire_temperatures_c"][wire]
        assert extent["min"] >= 49.5 and extent["max"] <= 55.5
    # The rebuilt wires agree with what the sensor read (the hotter wire, 0.02 degC noise).
    closed = read_run(out / "closed_loop")
    measured = closed.get("wire_temperature").fields["temperature"]
    assert np.max(np.abs(wire_temperatures_c(closed).max(axis=1) - measured)) < 0.1
    assert (out / "report.png").stat().st_size > 0
    # The amplifier's wire model followed, below its cutoff: no false trip on an honest run.
    simulator_log = (out / "logs" / "closed_loop-plant_sim.log").read_text()
    assert "MODEL_OVER_TEMPERATURE" not in simulator_log and "SEVERAL_SOURCES" not in simulator_log


def test_the_amplifiers_wire_model_is_reported_in_real_time_without_a_false_trip(ros_env, tmp_path):
    out = tmp_path / "joule-realtime"
    result = sma("run", "physical-simulation", "--realtime", "--set", "duration_s=5.0", "--out", str(out),
                 env=ros_env)
    assert result.returncode == 0, result.stderr
    guard = json.loads((out / "report.json").read_text())["amplifier"]["wire_guard"]
    assert guard["trips"] == {} and 55.0 < guard["peak_modelled_c"] < 60.0, guard
    assert "wire model peak" in result.stdout


def test_the_amplifiers_trips_are_in_the_bag_and_the_report_in_lockstep(ros_env, tmp_path):
    """An MPC allowed up to 59 degC holds the wires where the amplifier's wire model (the hot side
    of its uncertainty) passes its 60 degC cutoff: the trip is published on shield_status when it
    happens, recorded, and counted in the report, which a lockstep run has no stats file for."""
    out = tmp_path / "tripped"
    result = sma("run", "physical-simulation", "--set", "controller.temperature_max_c=59.0", "--set",
                 "duration_s=5.0", "--out", str(out), env=ros_env)
    assert result.returncode == 0, result.stderr
    status = read_run(out / "closed_loop").get("shield_status")
    trips = status.fields["trips"]
    assert trips[0][ShieldStatus.TRIP_MODEL_OVER_TEMPERATURE] == 1  # sent as it tripped, early in the run
    assert status.fields["samples"][0] < 500 and status.fields["samples"][-1] == 500  # then once at the end
    report = json.loads((out / "report.json").read_text())
    assert report["amplifier"]["trips"] == {"MODEL_OVER_TEMPERATURE": 1}, report["amplifier"]
    assert "trips {'MODEL_OVER_TEMPERATURE': 1}" in result.stdout

"""The `sma` command's errors: one line naming what is wrong, never a traceback; a bug is no usage error."""

import os
import shutil
from pathlib import Path

import pytest

from sma_beam_model import catalog
from sma_cli import main as cli
from sma_cli.verbs import describe as describe_verb
from sma_common import topics
from sma_hardware_bridge.session import load_key
from sma_recording.bag_format import typestore
from sma_recording.errors import BagError
from sma_recording.reader import check_integrity


def run_cli(capsys, *argv):
    code = cli.main(list(argv))
    captured = capsys.readouterr()
    return code, captured.err.strip()


def test_a_bad_setting_is_a_one_line_usage_error(capsys):
    code, err = run_cli(capsys, "describe", "paper-simulation", "--set", "controller.horizon=0")
    assert code == 2 and err.count("\n") == 0
    assert err.startswith("sma: error: ") and "controller.horizon: must be 1 to 200" in err


def test_a_bad_scenario_file_is_named_with_its_field(capsys, tmp_path):
    shipped = catalog.scenario_path("paper-simulation").read_text()
    scenario = tmp_path / "bad.yaml"
    scenario.write_text(shipped.replace("sample_time_s: 0.01", "sample_time_s: -1.0"))
    code, err = run_cli(capsys, "describe", str(scenario))
    assert code == 2 and err.count("\n") == 0
    assert f"{scenario}: sample_time_s" in err


@pytest.mark.parametrize("what", ["missing", "not a bag", "garbage metadata"])
def test_a_directory_that_is_no_bag_is_a_one_line_error(capsys, tmp_path, what):
    bag = tmp_path / "bag"
    if what != "missing":
        bag.mkdir()
    if what == "garbage metadata":
        (bag / "metadata.yaml").write_text("rosbag2_bagfile_information: [unclosed\n")
    code, err = run_cli(capsys, "replay-controller", str(bag))
    assert code == 2 and err.count("\n") == 0
    assert str(bag) in err and "Traceback" not in err


def test_an_internal_value_error_is_not_reported_as_a_usage_error(monkeypatch):
    def broken(_args):
        raise ValueError("a bug")

    monkeypatch.setattr(describe_verb, "main", broken)
    with pytest.raises(ValueError, match="a bug"):
        cli.main(["describe", "paper-simulation"])


REFERENCE = Path(__file__).resolve().parents[3] / "bags" / "paper-simulation"


def test_a_negative_replay_tolerance_is_a_one_line_error(capsys):
    code, err = run_cli(capsys, "replay-controller", str(REFERENCE / "closed_loop"), "--tolerance=-1e-9")
    assert code == 2 and err.count("\n") == 0 and "--tolerance: must be zero or positive" in err


@pytest.fixture
def truncated_run(tmp_path):
    """A copy of the reference run whose closed-loop .mcap lost its second half (a killed recorder)."""
    run = tmp_path / "run"
    shutil.copytree(REFERENCE, run)
    mcap = run / "closed_loop" / "closed_loop.mcap"
    os.truncate(mcap, mcap.stat().st_size // 2)
    return run


@pytest.mark.parametrize("command", ["report", "replay-controller", "play", "identify"])
def test_a_truncated_bag_is_a_one_line_error_that_says_so(capsys, truncated_run, command, monkeypatch):
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    monkeypatch.setenv("ROS_DOMAIN_ID", "12")  # play starts a node: this file's graph only
    source = truncated_run if command in ("report", "identify") else truncated_run / "closed_loop"
    if command == "identify":
        shutil.rmtree(truncated_run / "open_loop")  # so that it reads the truncated closed loop
    code, err = run_cli(capsys, command, str(source))
    last = err.splitlines()[-1]
    assert code == 2 and "Traceback" not in err
    assert "closed_loop.mcap: truncated: its recorder never finalised it" in last


def test_a_bag_without_its_mcap_file_is_a_one_line_error(capsys, tmp_path):
    run = tmp_path / "run"
    shutil.copytree(REFERENCE, run)
    (run / "closed_loop" / "closed_loop.mcap").unlink()
    code, err = run_cli(capsys, "report", str(run))
    assert code == 2 and err.count("\n") == 0 and "closed_loop.mcap" in err


def test_an_output_directory_that_is_a_file_is_refused_before_anything_starts(capsys, tmp_path):
    out = tmp_path / "a-file"
    out.write_text("")
    code, err = run_cli(capsys, "run", "paper-simulation", "--out", str(out))
    assert code == 2 and err.count("\n") == 0 and str(out) in err


def test_a_flipped_bit_is_caught_by_the_crcs(capsys, tmp_path):
    """A bag as the recorder writes it (CRC on every chunk), one bit flipped in its data."""
    from sma_recording.writer import BagWriter

    bag = tmp_path / "run" / "closed_loop"
    writer = BagWriter(bag, {"sma.run": "closed_loop"})
    topic = writer.add_topic("/tip_deflection", "sma_interfaces/msg/TipDeflection", topics.STREAM_QOS)
    store = typestore()
    types = store.types
    header = types["std_msgs/msg/Header"](types["builtin_interfaces/msg/Time"](0, 0), "")
    message = store.serialize_cdr(types["sma_interfaces/msg/TipDeflection"](header, 0.004),
                                  "sma_interfaces/msg/TipDeflection")
    for tick in range(2000):
        writer.write(topic, tick * 10_000_000, bytes(message), tick + 1)
    writer.close({})
    check_integrity(bag)  # intact
    mcap = bag / "closed_loop.mcap"
    data = bytearray(mcap.read_bytes())
    data[len(data) // 3] ^= 0x10
    mcap.write_bytes(bytes(data))
    with pytest.raises(BagError, match=r"closed_loop\.mcap: corrupt: "):
        check_integrity(bag)
    code, err = run_cli(capsys, "report", str(tmp_path / "run"))
    assert code == 2 and err.count("\n") == 0 and "corrupt" in err


@pytest.mark.parametrize(("arguments", "message"), [
    (["--rig", "tcp://rig:5006"], "not a rig; give virtual-udp, virtual-serial, udp://HOST:PORT or serial:///dev/ttyX"),
    (["--rig", "udp://rig"], "a UDP rig is udp://HOST:PORT"),
    (["--rig", "serial://dev/ttyUSB0"], "a serial rig is serial:///dev/ttyX"),
    (["--rig", "udp://10.0.0.2:5006"], "a real rig needs --calibration FILE"),
    (["--rig", "virtual-udp", "--calibration", "/nonexistent.yaml"], "--calibration /nonexistent.yaml: no such file"),
    (["--rt-priority", "20"], "--rt-priority schedules a real-time run: add --realtime or --rig"),
])
def test_a_bad_rig_or_scheduling_is_a_one_line_error_before_anything_starts(capsys, tmp_path, arguments, message):
    code, err = run_cli(capsys, "run", "paper-simulation", "--out", str(tmp_path / "run"), *arguments)
    assert code != 0 and err.count("\n") == 0 and message in err, err
    assert not (tmp_path / "run").exists()


def test_rig_key_writes_a_private_key_the_bridge_reads_and_never_overwrites_one(capsys, tmp_path):
    key_file = tmp_path / "rig.key"
    code, _err = run_cli(capsys, "rig-key", str(key_file))
    assert code == 0 and key_file.stat().st_mode & 0o777 == 0o600 and len(load_key(key_file)) == 32
    before = key_file.read_text()
    code, err = run_cli(capsys, "rig-key", str(key_file))
    assert code == 2 and "exists already" in err and err.count("\n") == 0 and key_file.read_text() == before


@pytest.mark.parametrize("value", ["0", "-5", "nan"])
def test_a_bad_stall_timeout_is_a_one_line_usage_error_before_anything_runs(capsys, tmp_path, value):
    code, err = run_cli(capsys, "run", "paper-simulation", "--stall-timeout", value, "--out", str(tmp_path / "r"))
    assert code == 2 and err.count("\n") == 0 and "--stall-timeout: must be a positive number" in err
    assert not (tmp_path / "r").exists()


def test_an_output_directory_holding_a_run_or_inside_a_bag_is_a_usage_error(capsys, tmp_path):
    (tmp_path / "run" / "closed_loop").mkdir(parents=True)
    code, err = run_cli(capsys, "run", "paper-simulation", "--out", str(tmp_path / "run"))
    assert code == 2 and err.count("\n") == 0 and "closed_loop exists already" in err
    bag = tmp_path / "bag"
    bag.mkdir()
    (bag / "metadata.yaml").write_text("rosbag2_bagfile_information: {}\n")
    code, err = run_cli(capsys, "run", "paper-simulation", "--out", str(bag / "runs" / "one"))
    assert code == 2 and err.count("\n") == 0 and f"inside the bag {bag}" in err
    assert not (bag / "runs").exists()  # refused before anything was made


@pytest.mark.parametrize("path", ["/tmp/a #b/scenario.yaml", "/tmp/key: value/scenario.yaml", "/tmp/'quoted\"",
                                  "/tmp/[list]/{map}", "/tmp/yes", "/tmp/0.5"])
def test_a_path_handed_to_a_node_reads_back_as_exactly_that_string(path):
    """A node's `-p NAME:=VALUE` and a parameter file read VALUE as YAML: a path with " #" or ": "
    would be cut or read as a mapping, so the orchestrator hands paths over as YAML strings."""
    import yaml

    from sma_cli.running.rig import yaml_string

    assert yaml.safe_load(yaml_string(path)) == path

"""A corpus of damaged copies of the shipped paper-simulation run, each through `sma report`,
`sma replay-controller`, `sma play`, `sma identify` and `sma recover`: never a traceback, never exit
0 with figures other than the undamaged run's; a damaged metadata.yaml is rebuilt from the bag's
own (CRC-protected) record."""

import contextlib
import io
import json
import re
import shutil
import struct
from pathlib import Path

import pytest
import yaml

from sma_cli import main as cli

SHIPPED = Path(__file__).resolve().parents[3] / "bags" / "paper-simulation"
MCAP = Path("closed_loop") / "closed_loop.mcap"
METADATA = Path("closed_loop") / "metadata.yaml"


def _flip(data: bytes, offset: int, mask: int = 0x01) -> bytes:
    return data[:offset] + bytes([data[offset] ^ mask]) + data[offset + 1:]


def _summary_start(data: bytes) -> int:
    return struct.unpack_from("<Q", data, len(data) - 37 + 9)[0]  # the footer's first field


def _inside_the_middle_chunk(data: bytes) -> int:
    """An offset in the compressed data of the file's middle chunk (whatever lies between chunks)."""
    chunks, position = [], 8
    while position + 9 <= len(data):
        opcode, length = struct.unpack_from("<BQ", data, position)
        if opcode == 0x06:  # a chunk record
            chunks.append((position, length))
        if opcode == 0x0F:  # the end of the data section
            break
        position += 9 + length
    position, length = chunks[len(chunks) // 2]
    return position + 9 + length // 2


def _sample_time_in_record(data: bytes) -> int:
    return data.index(b"sample_time_s: 0.01")  # in the run's own record, the file's first


# name -> what it does to the closed loop's MCAP bytes
MCAP_DAMAGE = {
    "truncated to 10 %": lambda d: d[: len(d) // 10],
    "truncated to 50 %": lambda d: d[: len(d) // 2],
    "truncated by 100 bytes": lambda d: d[:-100],
    "truncated by 1 byte": lambda d: d[:-1],
    "a bit flipped in a chunk": lambda d: _flip(d, _inside_the_middle_chunk(d), 0x10),
    "a bit flipped in the chunk index": lambda d: _flip(d, _summary_start(d) + 200),
    "a bit flipped late in the summary": lambda d: _flip(d, (_summary_start(d) + len(d)) // 2),
    "a digit changed in the run's record": lambda d: d.replace(b"sample_time_s: 0.01", b"sample_time_s: 0.02", 1),
    "0xFF in the run's record": lambda d: _flip(d, _sample_time_in_record(d), 0xFF ^ ord("s")),
    "4 KiB zeroed at 5.6 %": lambda d: d[: int(len(d) * 0.056)] + bytes(4096) + d[int(len(d) * 0.056) + 4096:],
    "the magic flipped": lambda d: _flip(d, 0),
}
# name -> what it does to the closed loop's metadata.yaml text
METADATA_DAMAGE = {
    "metadata.yaml: a digit of the scenario changed": lambda t: t.replace("sample_time_s: 0.01", "sample_time_s: 0.02",
                                                                          1),
    "metadata.yaml: empty": lambda _t: "",
    "metadata.yaml: cut inside a quoted value": lambda t: t[: t.index("sma.scenario") + len("sma.scenario: \"")],
    "metadata.yaml: a topic's type gone": lambda t: t.replace("      type: sensor_msgs/msg/Temperature\n", "", 1),
}


def _sma(capsys, *argv):
    code = cli.main([str(a) for a in argv])
    captured = capsys.readouterr()
    return code, captured.out, captured.err.strip()


def _copy(tmp_path: Path, name: str) -> Path:
    run = tmp_path / name.replace(" ", "_").replace(":", "").replace("%", "pc")
    shutil.copytree(SHIPPED, run, ignore=shutil.ignore_patterns("report.*"))
    return run


@pytest.fixture(scope="module")
def undamaged(tmp_path_factory):
    run = _copy(tmp_path_factory.mktemp("undamaged"), "run")
    assert cli.main(["report", str(run), "--json"]) == 0
    return json.loads((run / "report.json").read_text())


def _identified(capsys, bag: Path, out: Path):
    """`sma identify BAG`: its exit code, its stderr, and the models it wrote (None unless exit 0)."""
    code, _out, err = _sma(capsys, "identify", bag, "--out", out)
    return code, err, _models(out) if code == 0 else None


def _models(path: Path) -> dict:
    model = yaml.safe_load(path.read_text())
    return {key: model[key] for key in ("deformation", "thermal")}


def _played(capsys, bag: Path):
    """`sma play BAG` at 1000x (to no subscriber): its exit code, stderr and how many it sent."""
    code, out, err = _sma(capsys, "play", bag, "--rate", "1000")
    return code, err, _sent(out) if code == 0 else None


def _sent(stdout: str) -> int:
    (count,) = re.findall(r"sma play: (\d+) messages from", stdout)
    return int(count)


@pytest.fixture
def ros_domain(monkeypatch):
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    monkeypatch.setenv("ROS_DOMAIN_ID", "12")  # play starts a node: this package's graph only


@pytest.fixture(scope="module")
def undamaged_reads(tmp_path_factory):
    """The models identify fits to the undamaged closed loop, and how many messages play sends."""
    folder = tmp_path_factory.mktemp("undamaged-reads")
    bag = _copy(folder, "run") / "closed_loop"
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
        patch.setenv("ROS_DOMAIN_ID", "12")
        stdout = io.StringIO()
        with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(io.StringIO()):
            assert cli.main(["identify", str(bag), "--out", str(folder / "model.yaml")]) == 0
            assert cli.main(["play", str(bag), "--rate", "1000"]) == 0
    sent = _sent(stdout.getvalue())
    return _models(folder / "model.yaml"), sent


def _damaged(tmp_path, name):
    run = _copy(tmp_path, name)
    if name in MCAP_DAMAGE:
        (run / MCAP).write_bytes(MCAP_DAMAGE[name]((run / MCAP).read_bytes()))
    else:
        (run / METADATA).write_text(METADATA_DAMAGE[name]((run / METADATA).read_text()))
    return run


@pytest.mark.parametrize("name", [*MCAP_DAMAGE, *METADATA_DAMAGE])
def test_a_damaged_bag_is_one_line_exit_2_or_the_undamaged_figures_never_a_wrong_figure(capsys, tmp_path, name,
                                                                                      undamaged):
    run = _damaged(tmp_path, name)
    code, out, err = _sma(capsys, "report", run, "--json")
    if code == 0:
        assert json.loads(out) == undamaged, name
    else:
        assert code == 2 and err.count("\n") == 0 and str(run / "closed_loop") in err, (name, err)
    code, out, err = _sma(capsys, "replay-controller", run / "closed_loop")
    assert code in (0, 2) and err.count("\n") == 0, (name, err)
    if code == 0:
        assert "identical: 3000" in out, (name, out)


@pytest.mark.parametrize("name", [*MCAP_DAMAGE, *METADATA_DAMAGE])
def test_play_and_identify_of_a_damaged_bag_refuse_in_one_line_or_give_what_the_undamaged_gives(
        capsys, tmp_path, name, ros_domain, undamaged_reads):
    models, sent = undamaged_reads
    bag = _damaged(tmp_path, name) / "closed_loop"
    code, err, identified = _identified(capsys, bag, tmp_path / "model.yaml")
    assert code in (0, 2) and "Traceback" not in err, (name, err)
    if code == 0:
        assert identified == models, name
    else:
        assert str(bag) in err.splitlines()[-1], (name, err)
    code, err, played = _played(capsys, bag)
    assert code in (0, 2) and err.count("\n") == 0, (name, err)
    if code == 0:
        assert played == sent, name
    else:
        assert str(bag) in err, (name, err)


@pytest.mark.parametrize("name", [*MCAP_DAMAGE, *METADATA_DAMAGE])
def test_recover_rebuilds_or_refuses_in_one_line_and_what_it_rebuilds_reads(capsys, tmp_path, name, undamaged):
    run = _damaged(tmp_path, name)
    code, _out, err = _sma(capsys, "recover", run)
    assert code in (0, 2) and err.count("\n") == 0, (name, err)
    code, out, err = _sma(capsys, "report", run, "--json")
    assert code in (0, 2) and err.count("\n") == 0, (name, err)
    if name.startswith("metadata.yaml"):  # rebuilt from the MCAP, whose record is intact: the same run
        assert code == 0 and {k: v for k, v in json.loads(out).items() if k != "messages"} == {
            k: v for k, v in undamaged.items() if k != "messages"}, name
    if name == "a digit changed in the run's record":  # only the data section's CRC could tell: refused
        assert code == 2, name


def _closed_loop_messages(run: Path) -> int:
    from rosbags.rosbag2 import Reader

    with Reader(run / "closed_loop") as reader:
        return reader.message_count


@pytest.mark.parametrize(("name", "kept_at_least"), [("4 KiB zeroed at 5.6 %", 0.9), ("a bit flipped in a chunk", 0.9),
                                                     ("truncated to 50 %", 0.45)])
def test_recover_keeps_every_intact_chunk_after_the_damage_and_names_the_gap(capsys, tmp_path, name, kept_at_least):
    """Not the first damaged chunk's stop: each chunk after it that passes its CRC is kept too; a
    damaged stretch inside the run is named as a time range."""
    whole = _closed_loop_messages(SHIPPED)
    run = _damaged(tmp_path, name)
    code, out, err = _sma(capsys, "recover", run)
    assert code == 0, err
    kept = _closed_loop_messages(run)
    assert kept_at_least * whole <= kept < whole, (name, kept, whole)
    if not name.startswith("truncated"):
        assert "damaged stretches lost between" in out, out


def test_a_damaged_magic_is_named_and_recover_restores_it_losing_nothing(capsys, tmp_path, undamaged):
    run = _damaged(tmp_path, "the magic flipped")
    code, _out, err = _sma(capsys, "report", run)
    assert code == 2 and "does not start as an MCAP file does (damaged magic bytes)" in err, err
    code, out, err = _sma(capsys, "recover", run)
    assert code == 0 and "damaged magic bytes restored" in out, out + err
    assert _closed_loop_messages(run) == _closed_loop_messages(SHIPPED)
    code, out, _err = _sma(capsys, "report", run, "--json")
    assert code == 0 and {k: v for k, v in json.loads(out).items() if k != "messages"} == {
        k: v for k, v in undamaged.items() if k != "messages"}


@pytest.mark.parametrize(("name", "said"), [
    ("metadata.yaml: empty", "metadata.yaml: damaged: empty"),
    ("metadata.yaml: cut inside a quoted value", "metadata.yaml: damaged: not YAML (line "),
    ("metadata.yaml: a topic's type gone",
     "metadata.yaml: damaged: incomplete (no topics_with_message_count[0].topic_metadata.type)")])
def test_a_damaged_metadata_file_is_said_in_the_projects_words(capsys, tmp_path, name, said):
    """Not the readers' internals ("'NoneType' object is not subscriptable", a parser's dump)."""
    run = _damaged(tmp_path, name)
    code, _out, err = _sma(capsys, "report", run)
    assert code == 2 and said in err and "NoneType" not in err and "scanning" not in err, err

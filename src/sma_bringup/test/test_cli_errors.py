"""The `sma` command's errors: one line naming what is wrong, never a traceback; a bug is no usage error."""

import pytest

from sma_beam_model import catalog
from sma_bringup import cli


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

    monkeypatch.setattr(cli, "_describe", broken)
    with pytest.raises(ValueError, match="a bug"):
        cli.main(["describe", "paper-simulation"])

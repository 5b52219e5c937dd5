"""Lockstep runs are deterministic, and `sma replay-controller` reproduces them exactly."""

from conftest import sma
from rosbags.rosbag2 import Reader

from sma_bringup.bag_format import typestore


def commands(bag):
    store = typestore()
    with Reader(bag) as reader:
        connections = [c for c in reader.connections if c.topic == "/voltage_command"]
        return [(store.deserialize_cdr(raw, c.msgtype).header.stamp.nanosec,
                 store.deserialize_cdr(raw, c.msgtype).voltage) for c, _, raw in reader.messages(connections)]


def test_two_lockstep_runs_with_the_same_seed_send_identical_commands(paper_simulation_run, ros_env, tmp_path):
    again = tmp_path / "again"
    result = sma("run", "paper-simulation", "--out", str(again), env=ros_env)
    assert result.returncode == 0, result.stderr
    first, second = commands(paper_simulation_run / "closed_loop"), commands(again / "closed_loop")
    assert len(first) == 3001 and first == second  # a command a tick, and the 0 V on stopping


def test_replay_controller_reproduces_the_recorded_commands_exactly(paper_simulation_run, ros_env):
    result = sma("replay-controller", str(paper_simulation_run / "closed_loop"), env=ros_env)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "3000 ticks, 3000 with a recorded command; identical: 3000" in result.stdout


def test_the_reference_bags_are_reproduced_by_the_controller_and_give_their_report(ros_env, tmp_path):
    import json
    import shutil
    from pathlib import Path

    bags = Path(__file__).resolve().parent.parent / "bags"
    for name in ("paper-simulation", "paper-experiment"):
        # Self-contained: the bags carry their scenario and model, no path of the machine that made them.
        assert "model: paper-eq29" in (bags / name / "scenario.yaml").read_text()
        result = sma("replay-controller", str(bags / name / "closed_loop"), env=ros_env)
        assert result.returncode == 0, f"{name}: {result.stdout}{result.stderr}"
        copy = tmp_path / name
        for phase in ("closed_loop", "open_loop"):
            shutil.copytree(bags / name / phase, copy / phase)
        result = sma("report", str(copy), "--json", env=ros_env)
        assert result.returncode == 0, result.stderr
        assert json.loads(result.stdout) == json.loads((bags / name / "report.json").read_text())

"""Lockstep runs are deterministic, and `sma replay-controller` reproduces them exactly."""

import pytest
from conftest import sma
from rosbags.rosbag2 import Reader

from sma_recording.bag_format import typestore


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


def test_the_simulator_and_mpc_in_one_process_send_what_they_send_in_two(paper_simulation_run, ros_env, tmp_path):
    composed = tmp_path / "composed"
    result = sma("run", "paper-simulation", "--compose", "--out", str(composed), env=ros_env)
    assert result.returncode == 0, result.stderr
    assert (composed / "logs" / "closed_loop-sim_mpc.log").is_file()  # one process for both
    assert commands(composed / "closed_loop") == commands(paper_simulation_run / "closed_loop")
    assert "messages dropped: 0" in result.stdout


def test_replay_controller_reproduces_the_recorded_commands_exactly(paper_simulation_run, ros_env):
    result = sma("replay-controller", str(paper_simulation_run / "closed_loop"), env=ros_env)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "3000 ticks, 3000 with a recorded command; identical: 3000" in result.stdout


# The reference bags were made on another machine: OpenBLAS picks its kernels by the CPU, and the
# last bits differ (up to 5.7e-11 V seen). A run made here is still replayed exactly (above).
OTHER_MACHINE_TOLERANCE_V = 1e-9


def test_the_reference_bags_are_reproduced_by_the_controller_and_give_their_report(ros_env, tmp_path):
    import json
    import shutil
    from pathlib import Path

    bags = Path(__file__).resolve().parent.parent / "bags"
    for name in ("paper-simulation", "paper-experiment", "physical-simulation"):
        # Self-contained: the bags carry their scenario and model, no path of the machine that made them.
        assert "model: paper-eq29" in (bags / name / "scenario.yaml").read_text()
        result = sma("replay-controller", str(bags / name / "closed_loop"), "--tolerance",
                     repr(OTHER_MACHINE_TOLERANCE_V), env=ros_env)
        assert result.returncode == 0, f"{name}: {result.stdout}{result.stderr}"
        copy = tmp_path / name
        for phase in ("closed_loop", "open_loop"):
            shutil.copytree(bags / name / phase, copy / phase)
        result = sma("report", str(copy), "--json", env=ros_env)
        assert result.returncode == 0, result.stderr
        got, stored = json.loads(result.stdout), json.loads((bags / name / "report.json").read_text())
        assert _close(got, stored), f"{name}: {got} != {stored}"


def _close(got, want, rel=1e-9):
    """Equal, but for the last bits of floats (the report rebuilds the wires' temperatures with scipy,
    whose kernels differ by CPU as the controller's do)."""
    if isinstance(want, dict):
        return isinstance(got, dict) and got.keys() == want.keys() and all(_close(got[k], want[k], rel) for k in want)
    if isinstance(want, list):
        return isinstance(got, list) and len(got) == len(want) and all(map(_close, got, want, [rel] * len(want)))
    if isinstance(want, float) and isinstance(got, float):
        return got == pytest.approx(want, rel=rel, abs=1e-12)
    return got == want


TUNED = ["--param", "horizon=7", "--param", "soft_penalty=1.0e+5", "--param", "process_noise_m_s=1.0e-3",
         "--param", "deflection_noise_m=2.0e-5"]


def test_a_run_with_non_default_node_parameters_is_replayed_exactly_from_its_bag(ros_env, tmp_path):
    """The bag records the MPC's whole configuration (mpc_settings): replay rebuilds that one, not
    the defaults."""
    from sma_common import topics
    from sma_recording.reader import read_run

    out = tmp_path / "tuned"
    result = sma("run", "paper-simulation", "--set", "duration_s=5.0", *TUNED, "--out", str(out), env=ros_env)
    assert result.returncode == 0, result.stdout + result.stderr
    settings = read_run(out / "closed_loop").get(topics.MPC_SETTINGS)
    assert settings is not None and '"horizon": 7' in str(settings.fields["parameters_json"][0])
    result = sma("replay-controller", str(out / "closed_loop"), env=ros_env)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "500 ticks, 500 with a recorded command; identical: 500" in result.stdout
    # The tuning matters: the default controller on the same measurements would not send these commands.
    default = tmp_path / "default"
    assert sma("run", "paper-simulation", "--set", "duration_s=5.0", "--out", str(default),
               env=ros_env).returncode == 0
    assert commands(out / "closed_loop") != commands(default / "closed_loop")


def test_a_bad_node_parameter_is_refused_before_anything_starts(ros_env, tmp_path):
    for parameter, named in (("no_such=1", "no_such"), ("horizon=seven", "horizon"), ("horizon=500", "horizon"),
                             ("hard_voltage_limit_v=6.0", "beyond the hard limit 6.0 V")):
        result = sma("run", "paper-simulation", "--param", parameter, "--out", str(tmp_path / "x"), env=ros_env)
        assert result.returncode == 2, parameter
        assert named in result.stderr and "Traceback" not in result.stderr
        assert not (tmp_path / "x").exists()

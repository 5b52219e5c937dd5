"""A run stopped by SIGINT or by a dying node keeps finalised bags; bad options stop it before it starts."""

import contextlib
import json
import os
import signal
import subprocess
import time

import pytest
import yaml
from conftest import sma
from rosbags.rosbag2 import Reader

from sma_common import topics

START_TIMEOUT_S = 120.0


def start_run(out, env, own_group=False):
    """`sma run paper-experiment` in the background, returned once its closed loop is under way."""
    process = subprocess.Popen(["sma", "run", "paper-experiment", "--out", str(out)], env=env,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               start_new_session=own_group)
    wait_for_progress(process, "ticks")
    return process


def assert_finalised_bag(bag):
    metadata = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    counts = json.loads(metadata["custom_data"]["sma.recorder"])
    with Reader(bag) as reader:
        read = sum(1 for _ in reader.messages())
    assert read > 0 and read == sum(c["received"] for c in counts.values())
    return counts


def test_sigterm_to_the_whole_process_group_records_the_mpcs_final_zero_volts(ros_env, tmp_path):
    """Every process stops at once (a terminal closed, a supervisor's SIGTERM to the group): the
    recorder still takes the MPC's 0 V on stopping before it closes the bag."""
    from sma_recording.reader import read_run

    out = tmp_path / "terminated"
    process = start_run(out, ros_env, own_group=True)
    os.killpg(process.pid, signal.SIGTERM)
    process.communicate(timeout=120)
    assert_finalised_bag(out / "closed_loop")
    bag = read_run(out / "closed_loop")
    commands, ticks = bag.get("voltage_command"), bag.get("mpc_diagnostics")
    assert commands is not None and ticks is not None
    assert commands.fields["voltage"][-1] == 0.0
    assert len(commands) == len(ticks) + 1  # every tick's command recorded, and then the 0 V


def test_sigint_to_the_run_leaves_finalised_readable_bags(ros_env, tmp_path):
    out = tmp_path / "interrupted"
    process = start_run(out, ros_env)
    process.send_signal(signal.SIGINT)
    _, stderr = process.communicate(timeout=120)
    assert process.returncode == 1 and "interrupted" in stderr
    counts = assert_finalised_bag(out / "closed_loop")
    assert counts["/tip_deflection"]["received"] < 30_000


def test_a_node_that_dies_stops_the_run_naming_it_and_keeps_the_recording(ros_env, tmp_path):
    out = tmp_path / "mpc-dies"
    process = start_run(out, ros_env)
    # (the path goes over as a YAML string: quoted)
    killed = subprocess.run(["pkill", "-KILL", "-f", f"mpc_node.*scenario:=\"{out}"], check=False)
    assert killed.returncode == 0, "no mpc_node process found"
    _, stderr = process.communicate(timeout=120)
    assert process.returncode == 1
    assert "closed_loop-mpc_node exited with code -9" in stderr
    assert_finalised_bag(out / "closed_loop")


def test_bad_values_are_refused_before_anything_starts(ros_env, tmp_path):
    out = tmp_path / "never"
    result = sma("run", "paper-simulation", "--out", str(out), "--set", "controller.voltage_max_v=-1", env=ros_env)
    assert result.returncode == 2
    assert "controller.voltage_max_v: must admit 0 V, the wire's safe state" in result.stderr
    assert not out.exists()
    result = sma("run", "no-such-scenario", env=ros_env)
    assert result.returncode == 2 and "no-such-scenario" in result.stderr


def child_process(run, name):
    """The process of the run `run` whose command names `name` (psutil)."""
    import psutil

    (child,) = [child for child in psutil.Process(run.pid).children(recursive=True)
                if any(name in part for part in child.cmdline()[:3])]
    return child


def wait_for_progress(run, needle):
    """Until the run prints a progress line of its closed loop past 0 % that contains `needle`."""
    for line in run.stderr:  # progress lines; waits on the run's own output
        if line.startswith("closed_loop:") and needle in line and "  0.0%" not in line:
            return
    raise AssertionError(f"the run ended before it got under way: {run.wait()}")


def test_a_recorder_paused_at_the_end_is_caught_losing_the_tail(ros_env, tmp_path):
    """SIGSTOP of the recorder for longer than the simulator waits for its acknowledgements: the
    simulator ends without it, the bag lacks the run's last samples, and the run says so."""
    import psutil

    out = tmp_path / "run"
    process = subprocess.Popen(["sma", "run", "paper-simulation", "--out", str(out)], env=ros_env,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    wait_for_progress(process, "ticks")
    recorder, simulator = child_process(process, "recorder"), child_process(process, "plant_sim_node")
    recorder.suspend()
    try:
        # Until the simulator has ended its run without the recorder's acknowledgements (10 s).
        psutil.wait_procs([simulator], timeout=START_TIMEOUT_S)
    finally:
        recorder.resume()
    stdout, stderr = process.communicate(timeout=START_TIMEOUT_S)
    assert process.returncode == 1, stdout + stderr
    assert "this run is incomplete" in stderr
    report = json.loads((out / "report.json").read_text())
    assert report["messages_lost_at_end"]["closed_loop"], report["messages_lost_at_end"]


def test_a_recorder_paused_mid_run_through_the_rig_loses_nothing_unreported(ros_env, tmp_path):
    """The recorder stopped 6 s of a 1 kHz run through the virtual rig (more samples than any
    publisher keeps for it): whatever the bag lacks against what each node says it published is
    reported with exit 1; a complete bag exits 0 and ends with the MPC's final 0 V. (Over Fast DDS's
    shared memory a reader stopped this long may receive nothing more from the rig's path, so the
    final 0 V is then among what is reported lost: see docs/recording.md.)"""
    from sma_recording.reader import read_run

    out = tmp_path / "rig-run"
    process = subprocess.Popen(["sma", "run", "paper-experiment", "--rig", "virtual-udp", "--set", "duration_s=12",
                                "--out", str(out)], env=ros_env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               text=True)
    wait_for_progress(process, "virtual-udp")
    recorder = child_process(process, "recorder")
    recorder.suspend()
    time.sleep(6.0)  # the pause under test, not a wait for an event
    recorder.resume()
    stdout, stderr = process.communicate(timeout=START_TIMEOUT_S)
    report = json.loads((out / "report.json").read_text())
    published = {}
    for counts in (out / "published" / "closed_loop").glob("*.json"):
        published.update(json.loads(counts.read_text()))
    bag = read_run(out / "closed_loop")
    missing = {topic: count - bag.message_counts.get(topic, 0) for topic, count in published.items()
               if bag.message_counts.get(topic, 0) < count}
    assert report["messages"]["closed_loop"]["/tip_deflection"] > 0
    if missing:
        assert process.returncode == 1 and "this run is incomplete" in stderr, (missing, stderr)
        assert report["dropped_messages"] >= sum(missing.values())
    else:
        assert process.returncode == 0, stdout + stderr
        assert bag.get(topics.VOLTAGE_COMMAND).fields["voltage"][-1] == 0.0


@contextlib.contextmanager
def small_file_system(path, options):
    """A tmpfs mounted at `path` for the block (skips the test where mounting is not allowed)."""
    path.mkdir()
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(path)], capture_output=True)
    if mounted.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs ({options}) here: {mounted.stderr.decode().strip()}")
    try:
        yield path
    finally:
        subprocess.run(["umount", "--lazy", str(path)], capture_output=True)


def test_a_full_disk_is_reported_as_such(ros_env, tmp_path):
    """The recorder's log is on the full disk too, so the run itself says what happened."""
    with small_file_system(tmp_path / "small", "size=2m") as small:
        result = sma("run", "paper-experiment", "--out", str(small / "run"), env=ros_env)
    assert result.returncode == 1
    last = result.stderr.strip().splitlines()[-1]
    assert last.startswith(f"sma run: disk full: {small / 'run'} has ") and "recorder exited" in last


def test_an_output_on_a_read_only_file_system_is_a_one_line_error(ros_env, tmp_path):
    with small_file_system(tmp_path / "read-only", "ro,size=1m") as read_only:
        result = sma("run", "paper-simulation", "--out", str(read_only / "run"), env=ros_env)
    assert result.returncode == 2 and result.stderr.count("\n") == 1, result.stderr
    assert "Read-only file system" in result.stderr and str(read_only / "run") in result.stderr


def test_a_strangers_clock_in_a_lockstep_run_ends_it_with_exit_1_and_a_one_line_reason(ros_env, tmp_path):
    """A foreign /clock at 0 holds the lockstep loop: the run notices that the simulator makes no
    progress, stops every node (the MPC's 0 V) and names the stranger, instead of hanging."""
    import rclpy
    from rosgraph_msgs.msg import Clock

    from sma_testing.graph import ros_graph

    with ros_graph(int(ros_env["ROS_DOMAIN_ID"])) as (context, executor, add):
        stranger = rclpy.create_node("stranger_clock", context=context)
        clock = stranger.create_publisher(Clock, "/clock", 10)
        # The loop is held once a 0 lands between the simulator's /clock and its sample (the MPC
        # then refuses the sample as from the future, and the simulator waits for its answer): the
        # more often, the sooner. The run is long enough that it cannot end first (the 30 s run ended
        # in 2 s once, on a loaded machine, before it was held).
        stranger.create_timer(0.001, lambda: clock.publish(Clock()))
        add(stranger)
        out = tmp_path / "stalled"
        process = subprocess.Popen(["sma", "run", "paper-simulation", "--set", "duration_s=600", "--stall-timeout", "5",
                                    "--out", str(out)],
                                   env=ros_env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        while process.poll() is None:
            executor.spin_once(timeout_sec=0.01)
    _stdout, stderr = process.communicate(timeout=START_TIMEOUT_S)
    assert process.returncode == 1, stderr
    reason = stderr.strip().splitlines()[-1]
    assert reason.startswith("sma run: closed_loop: stalled: ") and "no progress for 5 s" in reason, stderr
    assert "/stranger_clock" in reason and "/plant_sim" in reason, reason
    assert_finalised_bag(out / "closed_loop")  # stopped cleanly: the recording is kept

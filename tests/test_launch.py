"""The launch file with the real upstream tools (`ros2 launch`, `ros2 lifecycle`), as a ROS user runs
it: the loop comes up, runs and ends by itself; two namespaced beams in lockstep each send what a
single-beam run sends; a manual deactivate/activate is left alone. Skipped where the tools are
not installed (a machine with neither apt Jazzy nor ../shared/ros2-tools)."""

import os
import shutil
import signal
import subprocess
import time

import numpy as np
import pytest
from conftest import RUN_TIMEOUT_S, sma

from sma_beam_model.catalog import scenario_path
from sma_recording.reader import read_run

pytestmark = pytest.mark.skipif(shutil.which("ros2") is None or shutil.which("sma") is None,
                                reason="ros2 (launch, ros2cli) is not installed here")


def launch(env, *arguments):
    return subprocess.Popen(["ros2", "launch", "sma_bringup", "sim_mpc.launch.py", *arguments], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def finish(process):
    output, _ = process.communicate(timeout=RUN_TIMEOUT_S)
    assert process.returncode == 0, output
    return output


def scenario_lasting(tmp_path, name, duration_s):
    """A copy of the shipped scenario `name` (30 s) that lasts `duration_s`: launch takes a file."""
    path = tmp_path / f"{name}-{duration_s:g}s.yaml"
    path.write_text(scenario_path(name).read_text().replace("duration_s: 30.0", f"duration_s: {duration_s}"))
    return path


def commands(bag):
    series = read_run(bag).get("voltage_command")
    assert series is not None
    return series.stamp_ns, series.fields["voltage"]


def test_the_launch_runs_the_closed_loop_records_it_and_ends_with_the_run(ros_env, tmp_path):
    output = finish(launch(ros_env, f"bag:={tmp_path / 'run'}"))
    assert "the simulated run is done" in output or "run complete" in output
    bag = tmp_path / "run" / "closed_loop"
    assert len(read_run(bag).get("tip_deflection")) == 3000
    result = sma("replay-controller", str(bag), env=ros_env)
    assert result.returncode == 0 and "identical: 3000" in result.stdout, result.stdout + result.stderr


def test_two_namespaced_beams_in_lockstep_each_send_what_a_single_beam_run_sends(
        ros_env, tmp_path, paper_simulation_run):
    beams = {name: launch(ros_env, f"namespace:={name}", f"bag:={tmp_path / name}") for name in ("beam1", "beam2")}
    for process in beams.values():
        finish(process)
    single_stamps, single_voltages = commands(paper_simulation_run / "closed_loop")
    for name in beams:
        bag = tmp_path / name / "closed_loop"
        assert f"/{name}/tip_deflection" in read_run(bag).message_counts
        stamps, voltages = commands(bag)
        assert len(stamps) >= 3000  # a command a tick (the 0 V on stopping may race the recorder)
        assert np.array_equal(stamps[:3000], single_stamps[:3000])
        assert np.array_equal(voltages[:3000], single_voltages[:3000])  # its own clock, not the other beam's
        result = sma("replay-controller", str(bag), env=ros_env)
        assert result.returncode == 0 and "identical: 3000" in result.stdout, result.stdout + result.stderr


CLI_CALL_TIMEOUT_S = 30.0


def lifecycle(env, *arguments):
    """`ros2 lifecycle ...`; a call still unanswered after CLI_CALL_TIMEOUT_S reads as no answer
    (empty stdout), for the caller to retry. The CLI waits for a service's response without a
    timeout, and a response the server sends before it has discovered the CLI's fresh reader is
    lost: seen once in CI, a `get` hanging past 120 s."""
    try:
        return subprocess.run(["ros2", "lifecycle", *arguments], env=env, capture_output=True, text=True,
                              timeout=CLI_CALL_TIMEOUT_S)
    except subprocess.TimeoutExpired as timeout:
        return subprocess.CompletedProcess(timeout.cmd, returncode=-1, stdout="",
                                           stderr=f"no answer in {CLI_CALL_TIMEOUT_S:.0f} s")


def wait_for_state(env, state, deadline_s=60.0, node="/mpc_node"):
    deadline = time.monotonic() + deadline_s
    while time.monotonic() < deadline:
        result = lifecycle(env, "get", node)
        if result.stdout.startswith(state):
            return True
        time.sleep(0.2)  # polling a CLI; nothing to wait on
    return False


def set_state(env, node, transition, state, attempts=5):
    """`ros2 lifecycle set NODE TRANSITION` until NODE is in `state` (the CLI's discovery of a node
    can lag behind the graph: "Node not found" on a loaded machine)."""
    for _ in range(attempts):
        result = lifecycle(env, "set", node, transition)
        if wait_for_state(env, state, deadline_s=10.0, node=node):
            return
    raise AssertionError(f"{node} never {state}: {result.stdout} {result.stderr}")


def test_a_manual_deactivate_and_activate_under_the_launch_is_left_alone(ros_env, tmp_path):
    process = launch(ros_env, "lockstep:=false", "record:=false")
    try:
        assert wait_for_state(ros_env, "active")
        set_state(ros_env, "/mpc_node", "deactivate", "inactive")
        # The launch brought the node up once: it must neither re-activate it nor die.
        assert process.poll() is None
        time.sleep(1.0)  # long enough for a wrongly re-triggered handler to act
        assert wait_for_state(ros_env, "inactive") and process.poll() is None
        set_state(ros_env, "/mpc_node", "activate", "active")
        assert process.poll() is None
        # An invalid request is refused, the node stays where it is.
        for _ in range(3):  # a CLI that found no node or got no answer is asked again
            refusal = lifecycle(ros_env, "set", "/mpc_node", "configure")
            if "Unknown transition requested" in refusal.stderr or "Transitioning" in refusal.stdout:
                break
        assert "Unknown transition requested" in refusal.stderr, refusal.stdout + refusal.stderr
        assert wait_for_state(ros_env, "active")
    finally:
        process.send_signal(signal.SIGINT)
        output, _ = process.communicate(timeout=RUN_TIMEOUT_S)
        subprocess.run(["ros2", "daemon", "stop"], env=ros_env, capture_output=True, timeout=60)
    assert "executed more than once" not in output


def test_ctrl_c_to_the_process_group_ends_every_node_cleanly_with_0_v_recorded_last(ros_env, tmp_path):
    """A terminal's Ctrl-C: SIGINT to launch and every node at once, then launch's own SIGINT."""
    process = subprocess.Popen(["ros2", "launch", "sma_bringup", "sim_mpc.launch.py", "scenario:=paper-experiment",
                                f"bag:={tmp_path / 'run'}"], env=ros_env, stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT, text=True, start_new_session=True)
    lines = []
    for line in process.stdout:  # waits on the launch's own output
        lines.append(line)
        if "plant_sim" in line and "started" in line.lower():
            break
    deadline = time.monotonic() + RUN_TIMEOUT_S
    bag = tmp_path / "run" / "closed_loop"
    while not list(bag.glob("*.mcap")) or next(bag.glob("*.mcap")).stat().st_size < 100_000:
        assert time.monotonic() < deadline and process.poll() is None, "".join(lines)
        time.sleep(0.2)  # until the recorder has written a first chunk; nothing to wait on
    os.killpg(process.pid, signal.SIGINT)
    output = "".join(lines) + process.communicate(timeout=RUN_TIMEOUT_S)[0]
    assert process.returncode == 0, output
    assert "exit code" not in output and "Traceback" not in output, output
    assert output.count("process has finished cleanly") == 3, output
    _, voltages = commands(bag)
    assert voltages[-1] == 0.0 and len(voltages) > 1


def test_the_mpc_launch_for_a_rig_brings_the_node_up_once_in_its_namespace_or_leaves_it_alone(ros_env):
    for autostart, state in (("true", "active"), ("false", "unconfigured")):
        process = subprocess.Popen(["ros2", "launch", "sma_bringup", "mpc.launch.py", "namespace:=rig1",
                                    f"autostart:={autostart}"], env=ros_env, stdout=subprocess.PIPE,
                                   stderr=subprocess.STDOUT, text=True)
        try:
            deadline = time.monotonic() + 60.0
            while not lifecycle(ros_env, "get", "/rig1/mpc_node").stdout.startswith(state):
                assert time.monotonic() < deadline and process.poll() is None, f"/rig1/mpc_node never {state}"
                time.sleep(0.2)  # polling a CLI; nothing to wait on
            parameter = subprocess.run(["ros2", "param", "get", "/rig1/mpc_node", "use_sim_time"], env=ros_env,
                                       capture_output=True, text=True, timeout=120)
            assert "False" in parameter.stdout, parameter.stdout + parameter.stderr
        finally:
            process.send_signal(signal.SIGINT)
            output, _ = process.communicate(timeout=RUN_TIMEOUT_S)
        assert process.returncode == 0 and "process has finished cleanly" in output, output
    subprocess.run(["ros2", "daemon", "stop"], env=ros_env, capture_output=True, timeout=60)


def test_two_namespaced_beams_in_real_time_each_answer_only_their_own_samples(ros_env, tmp_path):
    """Real time is not bit-identical to another run (wall-clock timing), but the beams stay apart:
    each MPC answers only its own simulator's samples, each bag holds only its own beam."""
    scenario = scenario_lasting(tmp_path, "paper-simulation", 3.0)
    beams = {name: launch(ros_env, f"namespace:={name}", "lockstep:=false", f"scenario:={scenario}",
                          f"bag:={tmp_path / name}") for name in ("beam1", "beam2")}
    for process in beams.values():
        finish(process)
    for name in beams:
        bag = read_run(tmp_path / name / "closed_loop")
        assert all(topic.startswith(f"/{name}/") for topic in bag.message_counts), bag.message_counts
        samples = bag.get("tip_deflection")
        stamps, _ = commands(tmp_path / name / "closed_loop")
        assert samples is not None and len(samples) == 300
        answered = np.isin(stamps, samples.stamp_ns)
        assert answered.sum() >= 0.9 * len(samples)  # a command a sample (a late one may be skipped)
        # Had it heard the other beam too, about half its commands would answer that beam's samples.
        assert answered.mean() >= 0.8, (answered.sum(), stamps.size)


# The recorder takes the last messages for up to 5 s, then finalises its bag (an fsync, which a
# busy disk can stretch).
RECORDER_CLOSE_S = 15.0


def test_sigterm_to_launch_alone_ends_every_node_at_0_v(ros_env, tmp_path):
    """What docker sends: SIGTERM to launch only. Upstream launch dies of it without signalling
    its children (launch#666); each node then gets SIGTERM from the kernel as its parent dies and
    stops as on Ctrl-C: the MPC's last command 0 V, the MPC and simulator gone within a second, the
    recorder's bag finalised."""
    import psutil

    process = subprocess.Popen(["ros2", "launch", "sma_bringup", "sim_mpc.launch.py", "scenario:=paper-experiment",
                                f"bag:={tmp_path / 'run'}"], env=ros_env, stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT, text=True)
    lines = []
    for line in process.stdout:  # waits on the launch's own output
        lines.append(line)
        if "plant_sim" in line and "started" in line.lower():
            break
    nodes = psutil.Process(process.pid).children(recursive=True)
    assert len(nodes) >= 3, nodes
    names = {node.pid: node.name() for node in nodes}
    # Until the loop runs (every node past its start-up, where it asks for the signal).
    deadline = time.monotonic() + RUN_TIMEOUT_S
    bag = tmp_path / "run" / "closed_loop"
    while not list(bag.glob("*.mcap")) or next(bag.glob("*.mcap")).stat().st_size < 100_000:
        assert time.monotonic() < deadline and process.poll() is None, "".join(lines)
        time.sleep(0.2)  # until the recorder has written a first chunk; nothing to wait on
    process.send_signal(signal.SIGTERM)
    process.communicate(timeout=RUN_TIMEOUT_S)
    launch_gone = time.monotonic()
    gone_s = {}
    while len(gone_s) < len(nodes) and time.monotonic() - launch_gone < RECORDER_CLOSE_S:
        for node in nodes:
            if node.pid not in gone_s and (not node.is_running() or node.status() == psutil.STATUS_ZOMBIE):
                gone_s[node.pid] = time.monotonic() - launch_gone
        time.sleep(0.01)  # polling the process table: there is no event for another's child's exit
    assert len(gone_s) == len(nodes), f"still running {RECORDER_CLOSE_S:g} s after launch: {nodes}"
    control = {names[pid]: round(seconds, 3) for pid, seconds in gone_s.items() if names[pid] != "recorder"}
    assert all(seconds < 1.0 for seconds in control.values()), control
    assert (bag / "metadata.yaml").is_file()  # the recorder finalised the bag
    _, voltages = commands(bag)
    assert voltages[-1] == 0.0 and len(voltages) > 1


def parent_launch_file(folder, kind, beams, child="sim_mpc.launch.py", child_arguments=None):
    """A bigger robot's bringup: `child` included under a PushRosNamespace per beam, in Python or XML."""
    child_arguments = child_arguments or (lambda beam: {"bag": str(folder / beam)})
    if kind == "xml":
        groups = "".join(
            f'<group><push-ros-namespace namespace="{beam}"/>'
            f'<include file="$(find-pkg-share sma_bringup)/launch/{child}">'
            + "".join(f'<arg name="{k}" value="{v}"/>' for k, v in child_arguments(beam).items())
            + "</include></group>" for beam in beams)
        path = folder / "bringup.launch.xml"
        path.write_text(f"<launch>{groups}</launch>\n")
        return path
    path = folder / "bringup.launch.py"
    path.write_text(f"""
from launch import LaunchDescription
from launch.actions import GroupAction, IncludeLaunchDescription
from launch.launch_description_sources import PythonLaunchDescriptionSource
from launch_ros.actions import PushRosNamespace
from launch_ros.substitutions import FindPackageShare
from launch.substitutions import PathJoinSubstitution

def generate_launch_description():
    child = PathJoinSubstitution([FindPackageShare("sma_bringup"), "launch", "{child}"])
    return LaunchDescription([GroupAction([PushRosNamespace(beam), IncludeLaunchDescription(
        PythonLaunchDescriptionSource(child), launch_arguments=arguments.items())])
        for beam, arguments in {({beam: child_arguments(beam) for beam in beams})!r}.items()])
""")
    return path


@pytest.mark.parametrize(("kind", "count"), [("py", 2), ("xml", 3)])
def test_beams_included_under_push_ros_namespace_each_run_on_their_own_clock_and_end_by_themselves(
        ros_env, tmp_path, paper_simulation_run, kind, count):
    beams = [f"beam{n}" for n in range(1, count + 1)]
    process = subprocess.Popen(["ros2", "launch", str(parent_launch_file(tmp_path, kind, beams))], env=ros_env,
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    output = finish(process)
    assert "Traceback" not in output and "exit code" not in output, output
    _, single_voltages = commands(paper_simulation_run / "closed_loop")
    for beam in beams:
        bag = read_run(tmp_path / beam / "closed_loop")
        assert bag.message_counts[f"/{beam}/clock"] == 3000 and bag.message_counts[f"/{beam}/tip_deflection"] == 3000
        _, voltages = commands(tmp_path / beam / "closed_loop")
        assert np.array_equal(voltages[:3000], single_voltages[:3000]), beam  # its own clock, no other's
        assert voltages[-1] == 0.0  # its MPC stopped with its run


def test_the_mpc_launch_included_twice_under_push_ros_namespace_brings_up_each_beams_mpc(ros_env, tmp_path):
    parent = parent_launch_file(tmp_path, "xml", ["beam1", "beam2"], child="mpc.launch.py",
                                child_arguments=lambda _beam: {"scenario": "paper-experiment"})
    process = subprocess.Popen(["ros2", "launch", str(parent)], env=ros_env, stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT, text=True, start_new_session=True)
    try:
        for beam in ("beam1", "beam2"):
            assert wait_for_state(ros_env, "active", node=f"/{beam}/mpc_node"), beam
    finally:
        os.killpg(process.pid, signal.SIGINT)
        output = process.communicate(timeout=RUN_TIMEOUT_S)[0]
    assert output.count("process has finished cleanly") == 2, output


def test_a_deactivate_and_activate_mid_run_in_lockstep_resumes_control(ros_env, tmp_path):
    """Sim time stands still while the MPC is inactive (the simulator waits for an answer); on
    activation the MPC answers the sample it holds, the run goes on to its end by itself, and the
    beam is damped as in an uninterrupted run."""
    from sma_beam_model.run_figures import settling_time_5pct_s

    # Long enough in lockstep for the CLI to find the node mid-run on a loaded machine (the 30 s
    # run can be over in a few seconds of wall time).
    scenario = scenario_lasting(tmp_path, "paper-experiment", 90.0)
    process = launch(ros_env, f"scenario:={scenario}", f"bag:={tmp_path / 'run'}")
    assert wait_for_state(ros_env, "active"), "/mpc_node never active"  # the CLI has found it
    bag = tmp_path / "run" / "closed_loop"
    deadline = time.monotonic() + RUN_TIMEOUT_S
    while not list(bag.glob("*.mcap")) or next(bag.glob("*.mcap")).stat().st_size < 100_000:
        assert time.monotonic() < deadline and process.poll() is None
        time.sleep(0.2)  # until the loop runs: the recorder's first chunk; nothing to wait on
    for transition, state in (("deactivate", "inactive"), ("activate", "active")):
        set_state(ros_env, "/mpc_node", transition, state)
        assert process.poll() is None, "the run ended before the MPC was deactivated and activated"
    finish(process)
    run = read_run(bag)
    samples = run.get("tip_deflection")
    assert len(samples) == 90_000  # every tick of the run, none lost to the pause
    _, voltages = commands(bag)
    assert voltages[-1] == 0.0 and np.count_nonzero(voltages) > 60_000, np.count_nonzero(voltages)
    settling_s = settling_time_5pct_s(samples.stamp_ns * 1e-9, samples.fields["deflection"])
    assert settling_s < 18.0, settling_s  # uninterrupted: 14.8 s; open loop: 22.0 s

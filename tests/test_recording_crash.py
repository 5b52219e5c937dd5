"""kill -9 of the recorder in the middle of a real-time run at 1 kHz (paper-experiment), at several
moments: `sma recover` rebuilds a finalised bag holding all but at most the last 100 ms before the
kill, read back by two independent readers (rosbags, through read_run, and the mcap library). In
lockstep, where the loop runs faster than the clock, the bound holds in bag time too, at 10 ms and
1 ms sample times.

The simulator and the MPC run composed (one process): with them as two processes a 2-core machine
at half its usual speed has no core left for the (niced) recorder, which then falls 0.1-1.4 s
behind the loop, and a kill loses that much (seen on the code before and after the rig protocol
2, 2 of 3 and 1 of 3 runs; the recorder's lag under starvation is issue 28's)."""

import random
import signal
import subprocess
import time

import psutil
import pytest
from conftest import RUN_TIMEOUT_S, sma
from mcap.reader import make_reader
from std_srvs.srv import Trigger

from sma_recording.reader import read_run
from sma_testing.graph import ros_graph

LOSS_BOUND_MS = 100.0


def the_recorder(run):
    (recorder,) = [child for child in psutil.Process(run.pid).children(recursive=True)
                   if any("recorder" in part for part in child.cmdline()[:3])]
    return recorder


def run_and_kill_the_recorder(out, env, after_s):
    """`sma run paper-experiment --realtime --compose`, its recorder killed `after_s` into the closed loop;
    the kill's wall time [ns]."""
    process = subprocess.Popen(["sma", "run", "paper-experiment", "--realtime", "--compose", "--out", str(out)],
                               env=env,
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, start_new_session=True)
    for line in process.stdout:  # progress lines; waits on the run's own output
        if line.startswith("closed_loop:") and "ticks" in line:
            break
    time.sleep(after_s)  # the moment of the crash is the parameter of the test
    recorder = the_recorder(process)
    killed_ns = time.time_ns()
    recorder.send_signal(signal.SIGKILL)
    output = process.communicate(timeout=RUN_TIMEOUT_S)[0]
    assert process.returncode == 1 and "recorder exited with code -9" in output, output
    return killed_ns


@pytest.mark.parametrize("after_s", [0.3, 2.0])
def test_after_kill_9_recovery_keeps_all_but_the_last_100_ms(ros_env, tmp_path, after_s):
    out = tmp_path / "run"
    killed_ns = run_and_kill_the_recorder(out, ros_env, after_s)
    bag = out / "closed_loop"
    assert sma("report", str(out), env=ros_env).returncode == 2  # unreadable before recovery
    result = sma("recover", str(out), env=ros_env)
    assert result.returncode == 0 and "recovered" in result.stdout, result.stdout + result.stderr
    samples = read_run(bag).get("tip_deflection")
    assert samples is not None and len(samples) > 100
    lost_ms = (killed_ns - int(samples.stamp_ns[-1])) * 1e-6
    assert lost_ms <= LOSS_BOUND_MS, f"{lost_ms:.1f} ms before the kill are missing"
    with (bag / "closed_loop.mcap").open("rb") as stream:
        reader = make_reader(stream, validate_crcs=True)
        summary = reader.get_summary()
        assert summary is not None and summary.statistics.message_count == sum(1 for _ in reader.iter_messages())
    assert (bag / "closed_loop.mcap.partial").is_file()
    again = sma("recover", str(bag), env=ros_env)
    assert again.returncode == 0 and "nothing to do" in again.stdout


def tick_answered(executor, client, attempts=10):
    """The simulator's tick, from its ~/progress service, asked until a call is answered:
    `wait_for_service` sees only the request's way, and a response sent before the server has
    discovered the client's reader is lost (its call is never answered; `sma run` asks again too)."""
    for _ in range(attempts):
        future = client.call_async(Trigger.Request())
        executor.spin_until_future_complete(future, timeout_sec=2.0)
        if future.done():
            return int(future.result().message.split("/")[0])
        client.remove_pending_request(future)
    raise AssertionError(f"{client.srv_name} never answered")


LOCKSTEP_RUN_S = 120
# Two moments each, drawn once (seeded by the case, so a failure is reproduced by running it again).
LOCKSTEP_KILLS = [(scenario, random.Random(f"{scenario}-{n}").uniform(0.2, 3.0))
                  for scenario in ("paper-simulation", "paper-experiment") for n in range(2)]


@pytest.mark.parametrize(("scenario", "after_s"), LOCKSTEP_KILLS)
def test_after_kill_9_in_lockstep_recovery_keeps_all_but_the_last_100_ms_of_bag_time(ros_env, tmp_path, scenario,
                                                                                     after_s):
    """The simulator's tick just before the kill is where the run had got to; the recovered bag must
    reach within 100 ms of bag time of it."""
    import rclpy

    from sma_beam_model.catalog import load_scenario

    ts_ns = round(load_scenario(scenario).scenario.sample_time_s * 1e9)
    out = tmp_path / "run"
    with ros_graph(int(ros_env["ROS_DOMAIN_ID"])) as (context, executor, add):
        node = add(rclpy.create_node("loss_probe", context=context))
        progress = node.create_client(Trigger, "/plant_sim/progress")
        # Long enough that the kill comes well before the end (lockstep runs 10x faster than the
        # clock at Ts = 10 ms, and the simulator must still be there to say its tick).
        process = subprocess.Popen(["sma", "run", scenario, "--set", f"duration_s={LOCKSTEP_RUN_S}", "--out", str(out)],
                                   env=ros_env,
                                   stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        for line in process.stdout:  # progress lines; waits on the run's own output
            if line.startswith("closed_loop:") and "ticks (" in line:
                break
        assert progress.wait_for_service(timeout_sec=30.0)
        recorder = the_recorder(process)
        time.sleep(after_s)  # the moment of the crash is the parameter of the test
        # Answered, then killed at once: the loss measured errs on the small side by the ticks of
        # those microseconds. Asked just after (or just before) the kill, the question was not always
        # answered (twice in fresh clones): the simulator may be held up writing to the killed
        # recorder's shared-memory port (docs/recording.md), and `sma run` stops it within about a
        # second of seeing the recorder gone.
        reached = tick_answered(executor, progress)
        recorder.send_signal(signal.SIGKILL)
        output = process.communicate(timeout=RUN_TIMEOUT_S)[0]
    assert process.returncode == 1 and "recorder exited with code -9" in output, output
    result = sma("recover", str(out), env=ros_env)
    assert result.returncode == 0, result.stdout + result.stderr
    samples = read_run(out / "closed_loop").get("tip_deflection")
    assert samples is not None and len(samples) > 10
    # Tick k is stamped k * Ts (the run starts at 0): the bag time the run had reached.
    lost_ms = (reached * ts_ns - int(samples.stamp_ns[-1])) * 1e-6
    print(f"{scenario}: killed {after_s:.2f} s in at tick {reached}: {lost_ms:.1f} ms of bag time lost")
    assert lost_ms <= LOSS_BOUND_MS, f"{lost_ms:.1f} ms of bag time before the kill are missing"

"""kill -9 of the recorder in the middle of a real-time run at 1 kHz (paper-experiment), at several
moments: `sma recover` rebuilds a finalised bag holding all but at most the last 100 ms before the
kill, read back by two independent readers (rosbags, through read_run, and the mcap library).

The simulator and the MPC run composed (one process): with them as two processes a 2-core machine
at half its usual speed has no core left for the (niced) recorder, which then falls 0.1-1.4 s
behind the loop, and a kill loses that much (seen on the code before and after the rig protocol
2, 2 of 3 and 1 of 3 runs; the recorder's lag under starvation is issue 28's)."""

import signal
import subprocess
import time

import psutil
import pytest
from conftest import RUN_TIMEOUT_S, sma
from mcap.reader import make_reader

from sma_recording.reader import read_run

LOSS_BOUND_MS = 100.0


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
    recorders = [child for child in psutil.Process(process.pid).children(recursive=True)
                 if any("recorder" in part for part in child.cmdline()[:3])]
    assert len(recorders) == 1
    killed_ns = time.time_ns()
    recorders[0].send_signal(signal.SIGKILL)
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

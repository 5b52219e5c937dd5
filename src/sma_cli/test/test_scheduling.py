"""How `sma run` schedules a real-time run's processes, and the clear refusals where it cannot."""

import subprocess

import pytest

from sma_cli.errors import RunError
from sma_cli.running import scheduling
from sma_cli.running.scheduling import Scheduling, check_rt_priority

COMMAND = ["/lib/x/node", "--ros-args"]


def test_in_real_time_the_recorder_is_niced_and_the_control_path_gets_fifo_only_when_asked():
    plain, fifo = Scheduling(realtime=True), Scheduling(realtime=True, rt_priority=30)
    assert plain.command("closed_loop-recorder", COMMAND) == ["nice", "-n", "10", *COMMAND]
    assert plain.command("closed_loop-mpc_node", COMMAND) == COMMAND
    for node in ("mpc_node", "plant_sim", "sim_mpc", "hardware_bridge", "virtual_rig"):
        assert fifo.command(f"open_loop-{node}", COMMAND) == ["chrt", "--fifo", "30", *COMMAND]
    assert fifo.command("closed_loop-recorder", COMMAND)[:3] == ["nice", "-n", "10"]


def test_a_lockstep_run_is_scheduled_as_usual():
    lockstep = Scheduling(realtime=False, rt_priority=30)
    assert lockstep.command("closed_loop-recorder", COMMAND) == COMMAND
    assert lockstep.command("closed_loop-mpc_node", COMMAND) == COMMAND


def test_a_priority_out_of_the_fifo_range_is_refused():
    with pytest.raises(RunError, match="SCHED_FIFO priorities are 1 to 99"):
        check_rt_priority(100)


def test_a_system_that_does_not_allow_real_time_scheduling_is_said_so(monkeypatch):
    refused = subprocess.CompletedProcess([], 1, "", "chrt: failed to set pid 0's policy: Operation not permitted")
    monkeypatch.setattr(scheduling.subprocess, "run", lambda *args, **kwargs: refused)
    with pytest.raises(RunError, match=r"does not allow real-time scheduling .*Operation not permitted.*CAP_SYS_NICE"):
        check_rt_priority(20)


def test_without_chrt_it_is_said_so(monkeypatch):
    monkeypatch.setattr(scheduling.shutil, "which", lambda _name: None)
    with pytest.raises(RunError, match="chrt command"):
        check_rt_priority(20)

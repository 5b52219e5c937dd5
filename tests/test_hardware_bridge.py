"""The MPC driving the virtual rig through the hardware bridge over a real UDP socket and over a
pseudo-terminal: the beam is damped as in simulation, and `kill -9` of the MPC leaves the device at
0 V within the shield's periods."""

import csv
import signal
import socket
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest
import rclpy
from lifecycle_msgs.msg import Transition
from lifecycle_msgs.srv import ChangeState
from rclpy.executors import SingleThreadedExecutor

from sma_beam_model.catalog import load_scenario
from sma_beam_model.plant import make_plant
from sma_bringup.run import executable
from sma_mpc_controller.closed_loop import run_closed_loop, run_open_loop
from sma_mpc_controller.config import MpcConfig
from sma_mpc_controller.controller import MpcController

SCENARIO = "paper-simulation"  # Ts = 10 ms: the shield's 3 periods leave a loaded machine room
DRIVE_S = 12.0
WATCHDOG_PERIODS = 3
TIMEOUT_S = 60.0


def calibration_file() -> Path:
    from ament_index_python.packages import get_package_share_directory

    return Path(get_package_share_directory("sma_hardware_bridge")) / "config" / "virtual_rig.yaml"


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def bring_up(context, names):
    node = rclpy.create_node("test_lifecycle", context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    try:
        for name in names:
            client = node.create_client(ChangeState, f"/{name}/change_state")
            assert client.wait_for_service(timeout_sec=TIMEOUT_S), f"{name} did not come up"
            for transition in (Transition.TRANSITION_CONFIGURE, Transition.TRANSITION_ACTIVATE):
                future = client.call_async(ChangeState.Request(transition=Transition(id=transition)))
                executor.spin_until_future_complete(future, timeout_sec=TIMEOUT_S)
                assert future.result() is not None and future.result().success, f"{name}: transition {transition}"
        # The two nodes discovered on the graph before the beam starts: a loaded machine can take
        # seconds to match the MPC's subscriptions with the bridge's publishers.
        deadline = time.monotonic() + TIMEOUT_S
        while time.monotonic() < deadline and not (
                node.count_subscribers("/tip_deflection") >= 1 and node.count_publishers("/tip_deflection") >= 1
                and node.count_subscribers("/voltage_command") >= 1 and node.count_publishers("/voltage_command") >= 1):
            executor.spin_once(timeout_sec=0.05)
        executor.spin_once(timeout_sec=1.0)  # and a moment for the matching itself
    finally:
        executor.shutdown()
        node.destroy_node()


def read_rig_log(path: Path):
    with path.open() as stream:
        rows = list(csv.DictReader(stream))
    deflection = np.array([float(r["deflection_m"]) for r in rows])
    applied = np.array([float(r["applied_v"]) for r in rows])
    answers = np.array([int(r["command_answers"]) for r in rows])  # the sample the held command answers
    return deflection, applied, answers


def wait_for_file(path: Path) -> str:
    deadline = time.monotonic() + TIMEOUT_S
    while not path.exists() and time.monotonic() < deadline:
        time.sleep(0.01)
    return path.read_text()


@pytest.mark.parametrize("link", ["udp", "serial"])
def test_the_mpc_damps_the_virtual_rig_through_the_bridge_and_kill_9_of_it_gives_zero(ros_env, tmp_path, link):
    """Over a real UDP socket, or a real pseudo-terminal as the serial line."""
    loaded = load_scenario(SCENARIO)
    period_s = loaded.scenario.sample_time_s
    calibration = str(calibration_file())
    log, port_file, start_file = tmp_path / "rig.csv", tmp_path / "rig.port", tmp_path / "rig.start"
    rig_command = [executable("sma_hardware_bridge", "virtual_rig"), "--scenario", SCENARIO,
                   "--calibration", calibration, "--log", str(log), "--port-file", str(port_file),
                   "--start-file", str(start_file)]
    if link == "udp":
        rig_port, bridge_port = free_udp_port(), free_udp_port()
        rig_command += ["--listen", f"127.0.0.1:{rig_port}", "--bridge", f"127.0.0.1:{bridge_port}"]
        device = ["-p", "udp_local_host:=127.0.0.1", "-p", f"udp_local_port:={bridge_port}",
                  "-p", f"udp_rig_port:={rig_port}"]
    processes = {"rig": subprocess.Popen([*rig_command, *(["--serial"] if link == "serial" else [])], env=ros_env)}
    if link == "serial":
        device = ["-p", "device:=serial", "-p", f"serial_port:={wait_for_file(port_file)}"]
    processes["bridge"] = subprocess.Popen([
        executable("sma_hardware_bridge", "hardware_bridge_node"), "--ros-args",
        "-p", f"calibration_file:={calibration}", "-p", f"sample_time_s:={period_s}",
        "-p", "device_timeout_periods:=100000", *device], env=ros_env)
    processes["mpc"] = subprocess.Popen([executable("sma_mpc_controller", "mpc_node"), "--ros-args",
                                         "-p", f"scenario:={SCENARIO}"], env=ros_env)
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=int(ros_env["ROS_DOMAIN_ID"]))
    try:
        bring_up(context, ["hardware_bridge", "mpc_node"])
        start_file.touch()  # the rig's clock, and the beam, start now
        time.sleep(DRIVE_S)  # the rig runs on its own clock; nothing here to wait on but time
        processes["mpc"].send_signal(signal.SIGKILL)
        processes["mpc"].wait(timeout=TIMEOUT_S)
        time.sleep(1.0)  # ≥ 100 periods: the shield's watchdog must have acted long before
        processes["rig"].send_signal(signal.SIGINT)
        assert processes["rig"].wait(timeout=TIMEOUT_S) == 0
    finally:
        for process in processes.values():
            if process.poll() is None:
                process.send_signal(signal.SIGINT)
                process.wait(timeout=TIMEOUT_S)
        rclpy.shutdown(context=context)

    deflection, applied, answers = read_rig_log(log)
    assert np.count_nonzero(applied) > 0.5 * DRIVE_S / period_s  # the MPC drove the wire

    # Damped: against the same plant left alone (0 V) over the same time from the same start; and
    # as much as the MPC damps it in a simulated closed loop (lockstep, no network, no delays).
    ticks = round(DRIVE_S / period_s)
    open_loop = run_open_loop(make_plant(loaded.scenario, loaded.models), ticks, period_s).deflection_m
    simulated = run_closed_loop(MpcController(MpcConfig(loaded.scenario, loaded.models)),
                                make_plant(loaded.scenario, loaded.models), ticks).deflection_m
    through_rig = deflection[:ticks]
    iae = {name: float(np.abs(y).sum()) for name, y in
           (("rig", through_rig), ("open", open_loop), ("simulated", simulated))}
    last_second = slice(ticks - round(1.0 / period_s), ticks)
    assert iae["rig"] < 0.97 * iae["open"], (iae, np.count_nonzero(applied[:ticks]))
    assert np.abs(through_rig[last_second]).max() < 0.9 * np.abs(open_loop[last_second]).max()
    assert abs(iae["rig"] - iae["simulated"]) < 0.03 * iae["simulated"], iae

    # kill -9: the last command the MPC sent, then 0 V within the watchdog's periods, and 0 V after
    # (the bridge's own writes after it answer the same sample as the MPC's last command).
    zero_from = np.flatnonzero(applied != 0.0)[-1] + 1
    last_mpc_command = np.flatnonzero(answers == answers[zero_from - 1])[0]  # applied from this period
    assert np.all(applied[zero_from:] == 0.0) and len(applied) - zero_from > 50
    assert zero_from - last_mpc_command <= WATCHDOG_PERIODS + 2, (last_mpc_command, zero_from)

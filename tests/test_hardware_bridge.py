"""The MPC driving the virtual rig through the hardware bridge over a real UDP socket and over a
pseudo-terminal: `sma run --rig` damps the beam as the simulator's closed loop does and reports it;
`kill -9` of the MPC leaves the device at 0 V within the shield's periods; a rig paused or gone is
reported and nothing stale is published."""

import contextlib
import csv
import json
import signal
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest
import rclpy
import yaml
from conftest import sma
from lifecycle_msgs.msg import Transition
from lifecycle_msgs.srv import ChangeState
from rclpy.executors import SingleThreadedExecutor
from sensor_msgs.msg import Temperature

from sma_beam_model.catalog import load_scenario
from sma_beam_model.plant import make_plant
from sma_beam_model.run_figures import settling_time_5pct_s
from sma_common import topics
from sma_common.executables import executable
from sma_hardware_bridge.calibration import with_new_key
from sma_hardware_bridge.devices.udp import free_udp_port
from sma_hardware_bridge.shield import Trip
from sma_interfaces.msg import ShieldStatus, TipDeflection, VoltageCommand
from sma_mpc_controller.closed_loop import run_closed_loop
from sma_mpc_controller.config import MpcConfig
from sma_mpc_controller.controller import MpcController
from sma_testing.graph import ros_graph

SCENARIO = "paper-simulation"  # Ts = 10 ms: the shield's 3 periods leave a loaded machine room
RUN_S = 20.0  # the closed loop settles (5 %) in about 16 s, the open loop in about 22 s
DRIVE_S = 3.0
WATCHDOG_PERIODS = 3
TIMEOUT_S = 60.0


def calibration_file(folder: Path) -> Path:
    """The virtual rig's calibration, keyed with a new key in `folder`."""
    from ament_index_python.packages import get_package_share_directory

    return with_new_key(Path(get_package_share_directory("sma_hardware_bridge")) / "config" / "virtual_rig.yaml",
                        folder)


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


def read_rig_watchdog(path: Path):
    """Per period: the command the rig held (its sequence) and whether its own watchdog held 0 V."""
    with path.open() as stream:
        rows = list(csv.DictReader(stream))
    return np.array([int(r["command_sequence"]) for r in rows]), np.array([r["watchdog"] == "1" for r in rows])


def wait_for_file(path: Path) -> str:
    deadline = time.monotonic() + TIMEOUT_S
    while not path.exists() and time.monotonic() < deadline:
        time.sleep(0.01)
    return path.read_text()


@pytest.mark.parametrize(("rig", "layout"), [("virtual-udp", []), ("virtual-serial", []),
                                             ("virtual-udp", ["--compose"])])
def test_sma_run_through_the_virtual_rig_damps_the_beam_as_the_simulated_loop_does(ros_env, tmp_path, rig, layout):
    """Through the bridge and the MPC as two processes, or as one (`bridge_mpc`)."""
    out = tmp_path / rig
    result = sma("run", SCENARIO, "--rig", rig, "--set", f"duration_s={RUN_S}", "--out", str(out), *layout,
                 env=ros_env)
    assert result.returncode == 0, result.stdout + result.stderr
    assert f"plant: rig {rig} through the hardware bridge" in result.stdout
    processes = {path.name.removeprefix("closed_loop-").removesuffix(".log")
                 for path in (out / "logs").glob("closed_loop-*.log")}
    assert ({"bridge_mpc"} if layout else {"hardware_bridge", "mpc_node"}) <= processes
    assert not ({"hardware_bridge", "mpc_node"} if layout else {"bridge_mpc"}) & processes
    report = json.loads((out / "report.json").read_text())
    assert (out / "report.png").stat().st_size > 10_000
    assert report["rig"]["rig"] == rig and report["dropped_messages"] == 0
    assert report["closed_loop"]["settling_time_5pct_s"] < report["open_loop"]["settling_time_5pct_s"] - 2.0
    # Real time on a loaded machine: a sample may go unanswered (a frame lost on the line, a late tick).
    # On a slow day of the 2-core machine the bridge's link over the pseudo-terminal sometimes stalled
    # once for about 330 ms (29 samples stale, 64 of 2,001 unanswered): a bound of 5 % allows one such.
    assert report["iae_ratio"] < 0.9 and report["realtime"]["unanswered_samples"] < 0.05 * report["ticks"]

    # Within noise of the same controller on the same plant, simulated in lockstep (no network,
    # no delays, no ADC): settling time and IAE.
    loaded = load_scenario(SCENARIO, {"duration_s": RUN_S})
    period_s = loaded.scenario.sample_time_s
    simulated = run_closed_loop(MpcController(MpcConfig(loaded.scenario, loaded.models)),
                                make_plant(loaded.scenario, loaded.models), loaded.scenario.ticks).deflection_m
    time_s = np.arange(simulated.size) * period_s
    assert abs(report["closed_loop"]["settling_time_5pct_s"] - settling_time_5pct_s(time_s, simulated)) < 0.5
    simulated_iae = float(np.abs(simulated).sum() * period_s)
    assert abs(report["closed_loop"]["iae"] - simulated_iae) < 0.03 * simulated_iae, (report, simulated_iae)


class Listener:
    """Hears the bridge (its samples and its shield status) and the MPC (its commands)."""

    def __init__(self, context):
        self.node = rclpy.create_node("test_listener", context=context)
        self.executor = SingleThreadedExecutor(context=context)
        self.executor.add_node(self.node)
        self.samples: list[tuple[float, float]] = []  # when each sample came (wall clock), its stamp [s]
        self.status: list[ShieldStatus] = []
        self.commands: list[VoltageCommand] = []
        self.node.create_subscription(VoltageCommand, topics.VOLTAGE_COMMAND, self.commands.append,
                                      topics.SUBSCRIBER_QOS)
        self.node.create_subscription(TipDeflection, topics.TIP_DEFLECTION, self._on_sample, topics.SUBSCRIBER_QOS)
        self.node.create_subscription(ShieldStatus, topics.SHIELD_STATUS, self.status.append, topics.SUBSCRIBER_QOS)

    def _on_sample(self, msg):
        self.samples.append((time.time(), msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9))

    def spin_until(self, condition, what):
        deadline = time.monotonic() + TIMEOUT_S
        while not condition():
            assert time.monotonic() < deadline, what
            self.executor.spin_once(timeout_sec=0.05)

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()


@contextlib.contextmanager
def rig_bridge_and_mpc(ros_env, tmp_path, link, composed=False, scenario=SCENARIO, rig_args=(), bridge_parameters=()):
    """The virtual rig (its clock not started), the bridge and the MPC as three processes (or,
    `composed`, the bridge and the MPC as one: `bridge_mpc`, under the key "bridge") over a real
    UDP socket or a real pseudo-terminal, brought up; yields the processes and a listener.
    `rig_args` go to the virtual rig, `bridge_parameters` (NAME:=VALUE) to the bridge."""
    period_s = load_scenario(scenario).scenario.sample_time_s
    calibration = str(calibration_file(tmp_path))
    log, port_file, start_file = tmp_path / "rig.csv", tmp_path / "rig.port", tmp_path / "rig.start"
    rig_command = [executable("sma_hardware_bridge", "virtual_rig"), "--scenario", scenario,
                   "--calibration", calibration, "--log", str(log), "--port-file", str(port_file),
                   "--start-file", str(start_file), "--stats", str(tmp_path / "rig.json"), *rig_args]
    if link == "udp":
        rig_port, bridge_port = free_udp_port(), free_udp_port()
        rig_command += ["--listen", f"127.0.0.1:{rig_port}", "--bridge", f"127.0.0.1:{bridge_port}"]
        device = ["-p", "udp_local_host:=127.0.0.1", "-p", f"udp_local_port:={bridge_port}",
                  "-p", f"udp_rig_port:={rig_port}"]
    processes = {"rig": subprocess.Popen([*rig_command, *(["--serial"] if link == "serial" else [])], env=ros_env)}
    if link == "serial":
        device = ["-p", "device:=serial", "-p", f"serial_port:={wait_for_file(port_file)}"]
    device += [a for parameter in bridge_parameters for a in ("-p", parameter)]
    if composed:
        bridge = {"calibration_file": calibration, "sample_time_s": period_s,
                  **{name: yaml.safe_load(text) for name, text in (a.split(":=") for a in device[1::2])}}
        parameters = tmp_path / "bridge_mpc.yaml"
        parameters.write_text(yaml.safe_dump({"hardware_bridge": {"ros__parameters": bridge},
                                              "mpc_node": {"ros__parameters": {"scenario": scenario}}}))
        processes["bridge"] = subprocess.Popen([executable("sma_bringup", "bridge_mpc"), "--ros-args",
                                                "--params-file", str(parameters)], env=ros_env)
    else:
        processes["bridge"] = subprocess.Popen([
            executable("sma_hardware_bridge", "hardware_bridge_node"), "--ros-args",
            "-p", f"calibration_file:={calibration}", "-p", f"sample_time_s:={period_s}", *device], env=ros_env)
        processes["mpc"] = subprocess.Popen([executable("sma_mpc_controller", "mpc_node"), "--ros-args",
                                             "-p", f"scenario:={scenario}"], env=ros_env)
    with ros_graph(int(ros_env["ROS_DOMAIN_ID"])) as graph:
        listener = Listener(graph.context)
        try:
            bring_up(graph.context, ["hardware_bridge", "mpc_node"])
            start_file.touch()  # the rig's clock, and the beam, start now
            # DRIVE_S of the MPC's commands (a loaded machine may take seconds more to match its endpoints).
            listener.spin_until(lambda: len(listener.commands) >= DRIVE_S / period_s, "the MPC's commands")
            yield processes, listener
        finally:
            listener.close()
            for process in processes.values():
                if process.poll() is None:
                    process.send_signal(signal.SIGINT)
                    process.wait(timeout=TIMEOUT_S)


@pytest.mark.parametrize("link", ["udp", "serial"])
def test_kill_9_of_the_mpc_gives_zero_at_the_device_and_a_paused_or_gone_rig_is_reported(ros_env, tmp_path, link):
    """Over a real UDP socket, or a real pseudo-terminal as the serial line."""
    period_s = load_scenario(SCENARIO).scenario.sample_time_s
    log = tmp_path / "rig.csv"
    with rig_bridge_and_mpc(ros_env, tmp_path, link) as (processes, listener):
        processes["mpc"].send_signal(signal.SIGKILL)
        processes["mpc"].wait(timeout=TIMEOUT_S)
        listener.spin_until(lambda: listener.status and listener.status[-1].last_trip_name == "WATCHDOG",
                            "the watchdog's trip on shield_status")

        # Paused: the bridge says the device is silent and publishes nothing; resumed: samples again.
        processes["rig"].send_signal(signal.SIGSTOP)
        listener.spin_until(lambda: listener.status[-1].device_silent, "device_silent while the rig is paused")
        silent_at = time.time()
        silenced = listener.status[-1].device_silences
        listener.spin_until(lambda: time.time() > silent_at + 0.5, "half a second of silence")  # 50 periods
        resumed_at = time.time()
        processes["rig"].send_signal(signal.SIGCONT)
        listener.spin_until(lambda: listener.samples[-1][0] > resumed_at and not listener.status[-1].device_silent,
                            "samples again once the rig resumes")
        assert not [arrived for arrived, _stamp in listener.samples if silent_at < arrived < resumed_at]
        first_stamp = next(stamp for arrived, stamp in listener.samples if arrived > resumed_at)
        assert first_stamp > resumed_at - 2 * period_s  # fresh, not a sample from before the pause

        # Gone (the rig process ends): silent again.
        processes["rig"].send_signal(signal.SIGINT)
        assert processes["rig"].wait(timeout=TIMEOUT_S) == 0
        listener.spin_until(lambda: listener.status[-1].device_silent and listener.status[-1].device_silences
                            == silenced + 1, "device_silent once the rig is gone")

    _deflection, applied, answers = read_rig_log(log)
    assert np.count_nonzero(applied) > 0.5 * DRIVE_S / period_s  # the MPC drove the wire
    # kill -9: the last command the MPC sent, then 0 V within the watchdog's periods, and 0 V after
    # (the bridge's own writes after it answer the same sample as the MPC's last command).
    zero_from = np.flatnonzero(applied != 0.0)[-1] + 1
    last_mpc_command = np.flatnonzero(answers == answers[zero_from - 1])[0]  # applied from this period
    assert np.all(applied[zero_from:] == 0.0) and len(applied) - zero_from >= 20
    assert zero_from - last_mpc_command <= WATCHDOG_PERIODS + 2, (last_mpc_command, zero_from,
                                                                  (tmp_path / "rig.json").read_text())


def watchdog_holds(held):
    """(first, end) of each run of periods in which the rig's own watchdog held 0 V."""
    edges = np.flatnonzero(np.diff(np.concatenate([[False], held, [False]]).astype(int)))
    return list(zip(edges[::2], edges[1::2], strict=True))


@pytest.mark.parametrize(("link", "composed"), [("udp", False), ("serial", False), ("udp", True), ("serial", True)])
def test_the_rig_falls_to_zero_by_itself_when_the_bridge_is_stopped_or_killed(ros_env, tmp_path, link, composed):
    """The host gone (SIGSTOP for a second, then kill -9 of the bridge, or of bridge_mpc): the
    rig's own watchdog gives 0 V within its timeout (3 periods) of the last command, measured at
    the device, and flags its samples; after SIGCONT the bridge opens a new session and control
    resumes."""
    period_s = load_scenario(SCENARIO).scenario.sample_time_s
    log = tmp_path / "rig.csv"
    with rig_bridge_and_mpc(ros_env, tmp_path, link, composed) as (processes, listener):
        processes["bridge"].send_signal(signal.SIGSTOP)
        stopped_at = time.monotonic()
        listener.spin_until(lambda: time.monotonic() > stopped_at + 1.0, "a second with the bridge stopped")
        resumed_at = time.time()
        processes["bridge"].send_signal(signal.SIGCONT)
        count = len(listener.commands)
        listener.spin_until(lambda: len(listener.commands) > count + DRIVE_S / period_s and listener.status
                            and listener.status[-1].header.stamp.sec > resumed_at
                            and not listener.status[-1].device_watchdog, "control again after SIGCONT")
        processes["bridge"].send_signal(signal.SIGKILL)
        processes["bridge"].wait(timeout=TIMEOUT_S)
        killed_at = time.monotonic()
        listener.spin_until(lambda: time.monotonic() > killed_at + 1.0, "a second with the bridge gone")
        processes["rig"].send_signal(signal.SIGINT)
        assert processes["rig"].wait(timeout=TIMEOUT_S) == 0

    _deflection, applied, _answers = read_rig_log(log)
    commands, held = read_rig_watchdog(log)
    long_holds = [(first, end) for first, end in watchdog_holds(held) if end - first >= 0.5 / period_s]
    assert len(long_holds) == 2, (watchdog_holds(held), (tmp_path / "rig.json").read_text())  # stopped, killed
    for first, end in long_holds:
        assert np.all(applied[first:end] == 0.0)
        last_command = np.flatnonzero(commands[:first] != commands[first - 1])[-1] + 1  # held from this period
        assert first - last_command <= WATCHDOG_PERIODS + 1, (last_command, first)
    stopped_end, killed_first = long_holds[0][1], long_holds[1][0]
    assert np.count_nonzero(applied[stopped_end:killed_first]) > DRIVE_S / period_s / 2  # control resumed
    assert np.all(applied[long_holds[1][0]:] == 0.0)


def test_a_competing_temperature_publisher_through_the_rig_gives_zero_volts_until_it_leaves(ros_env, tmp_path):
    """A stranger publishing 50 degC on wire_temperature beside the bridge, on physical-simulation:
    the MPC cannot tell its readings from the rig's, so it answers 0 V (SEVERAL_SOURCES) as long as
    both publish, and the rig gets 0 V; once the stranger leaves, control resumes."""
    with rig_bridge_and_mpc(ros_env, tmp_path, "udp", scenario="physical-simulation") as (_processes, listener):
        rogue = listener.node.create_publisher(Temperature, topics.WIRE_TEMPERATURE, topics.STREAM_QOS)
        timer = listener.node.create_timer(0.01, lambda: rogue.publish(Temperature(temperature=50.0)))
        heard = len(listener.commands)
        listener.spin_until(lambda: len(listener.commands) > heard + 50, "the MPC's commands with the stranger")
        # Discovery takes the graph's time: after it, every command is 0 V.
        zeroed = [c.voltage for c in listener.commands[heard:]]
        first_zero = zeroed.index(0.0)
        assert set(zeroed[first_zero:]) == {0.0}, zeroed
        listener.node.destroy_timer(timer)
        listener.node.destroy_publisher(rogue)
        heard = len(listener.commands)
        listener.spin_until(lambda: any(c.voltage != 0.0 for c in listener.commands[heard:]),
                            "the MPC driving again once the stranger left")


@pytest.mark.parametrize("fault", ["stuck:50", "offset:-15", "lag:2"])
def test_a_lying_temperature_channel_through_the_rig_cannot_heat_the_wire_past_the_cutoff(ros_env, tmp_path, fault):
    """physical-simulation through the virtual rig, its temperature channel stuck at 50 degC, 15 K
    low or 2 s late: the MPC believes it and heats on; the shield's wire model, fed only by the voltages
    the bridge wrote, gives 0 V before the true wire (the rig's plant) passes cutoff + 2 K, and
    says why on shield_status."""
    guard_trips = (Trip.MODEL_OVER_TEMPERATURE, Trip.SENSOR_DISAGREES)
    with rig_bridge_and_mpc(ros_env, tmp_path, "udp", scenario="physical-simulation",
                            rig_args=("--temperature-fault", fault),
                            bridge_parameters=("wire_model_file:=paper-eq29", "wire_ambient_c:=22.0",
                                               "wire_start_c:=50.0")) as (
            processes, listener):
        listener.spin_until(lambda: listener.status and any(listener.status[-1].trips[t] for t in guard_trips),
                            "the wire model's trip on shield_status")
        assert listener.status[-1].wire_guard and listener.status[-1].modelled_temperature >= 55.0
        listener.spin_until(lambda: len(listener.status) > 5, "the status after the trip")  # a second more
        processes["rig"].send_signal(signal.SIGINT)
        assert processes["rig"].wait(timeout=TIMEOUT_S) == 0
    with (tmp_path / "rig.csv").open() as stream:
        wire_c = np.array([float(row["temperature_c"]) for row in csv.DictReader(stream)])
    assert 55.0 < wire_c.max() <= 60.0 + 2.0, wire_c.max()  # it heated past the band, then stopped in time


def change_state(context, node_name, *transitions):
    """The lifecycle transitions of `node_name`, in turn, each one's success asserted."""
    node = rclpy.create_node("test_restart", context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    try:
        client = node.create_client(ChangeState, f"/{node_name}/change_state")
        assert client.wait_for_service(timeout_sec=TIMEOUT_S)
        for transition in transitions:
            future = client.call_async(ChangeState.Request(transition=Transition(id=transition)))
            executor.spin_until_future_complete(future, timeout_sec=TIMEOUT_S)
            assert future.result() is not None and future.result().success, f"{node_name}: transition {transition}"
    finally:
        executor.shutdown()
        node.destroy_node()


def test_the_bridge_restarted_through_cleanup_configure_activate_drives_the_rig_again(ros_env, tmp_path):
    """A new session with the rig on configure: its commands reach the device again (none dropped
    as older than the last session's); the shutdown transition then ends the bridge's process."""
    log = tmp_path / "rig.csv"
    with rig_bridge_and_mpc(ros_env, tmp_path, "udp") as (processes, listener):
        context = listener.node.context
        change_state(context, "hardware_bridge", Transition.TRANSITION_DEACTIVATE, Transition.TRANSITION_CLEANUP,
                     Transition.TRANSITION_CONFIGURE, Transition.TRANSITION_ACTIVATE)
        restarted_at = time.time()
        listener.spin_until(lambda: sum(1 for arrived, _ in listener.samples if arrived > restarted_at) > 200,
                            "samples again after the restart")
        listener.spin_until(lambda: listener.status and listener.status[-1].active, "the shield active again")
        commanded = len(listener.commands)
        listener.spin_until(lambda: len(listener.commands) > commanded + 100, "the MPC's commands after the restart")
        # The shutdown transition ends the bridge's process, as it ends the MPC's.
        change_state(context, "hardware_bridge", Transition.TRANSITION_ACTIVE_SHUTDOWN)
        assert processes["bridge"].wait(timeout=TIMEOUT_S) == 0
    sequences, _held = read_rig_watchdog(log)
    _deflection, applied, _answers = read_rig_log(log)
    (new_session,) = np.flatnonzero(np.diff(sequences) < 0) + 1  # its commands are numbered from 1 again
    assert np.count_nonzero(applied[new_session:]) > 50, applied[new_session:]  # the MPC's commands applied


def test_the_mpc_restarted_mid_run_in_real_time_drives_the_rig_again(ros_env, tmp_path):
    """Deactivate/activate, then cleanup/configure/activate of the MPC while the rig runs: after each
    it controls again (its non-zero commands come from the samples the bridge goes on sending)."""
    with rig_bridge_and_mpc(ros_env, tmp_path, "udp") as (_processes, listener):
        context = listener.node.context
        for transitions in ((Transition.TRANSITION_DEACTIVATE, Transition.TRANSITION_ACTIVATE),
                            (Transition.TRANSITION_DEACTIVATE, Transition.TRANSITION_CLEANUP,
                             Transition.TRANSITION_CONFIGURE, Transition.TRANSITION_ACTIVATE)):
            change_state(context, "mpc_node", *transitions)
            since = len(listener.commands)
            listener.spin_until(lambda since=since: sum(1 for c in listener.commands[since:] if c.voltage != 0.0) > 50,
                                "the MPC's commands again after its restart")

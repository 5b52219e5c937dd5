"""`sma run`: the closed loop and its open-loop reference as separate processes, as a launch would.

For each phase (an identification scenario has only the open-loop chirp) it starts the recorder,
the MPC node (closed loop only) and the plant simulator from their installed executables, brings
the MPC node through configure and activate with the lifecycle services, starts the simulator
with its ~/start service once the recorder has every publisher, shows progress, and stops the
nodes, then the recorder (SIGINT: 0 V, bag finalised), when the simulator has finished. A node
that dies stops the run: it says which node and why, and keeps what was recorded. Then it writes
report.json and report.png from the bags.

With a rig (`--rig`, see `rig.py`), the hardware bridge stands in for the simulator: a real-time
run through hardware_bridge_node (configured and activated like the MPC) and the rig, the virtual
rig started with the run's scenario and its clock started once the recorder has every publisher.
The open-loop phase is the same rig with no controller (the bridge holds 0 V). The report says
which rig, what its shield did, and the timing measured at the device (the virtual rig's).

With `--compose` the closed loop's simulator and MPC run in one process (`sim_mpc`), or with a
rig the bridge and the MPC (`bridge_mpc`), their parameters in one file.
"""

from __future__ import annotations

import contextlib
import dataclasses
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

import yaml
from lifecycle_msgs.msg import State, Transition
from lifecycle_msgs.srv import ChangeState, GetState
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from std_srvs.srv import Trigger

from sma_beam_model.catalog import LoadedScenario, load_scenario, model_path, shipped_models
from sma_beam_model.errors import ConfigError
from sma_beam_model.scenario import Mode, Scenario, ThermalKind
from sma_beam_model.typed_config import to_mapping
from sma_cli.errors import RunError
from sma_cli.reporting.report import RIG_FILE, RIG_STATS, SIM_STATS, published_counts_path, summary, write_report
from sma_cli.running.rig import Rig, bridge_device_parameters, check_calibration, parse_rig, yaml_string
from sma_cli.running.scheduling import Scheduling, check_rt_priority
from sma_common import published_counts, topics
from sma_common.executables import executable
from sma_common.process import ros_process
from sma_common.sensors import SENSORS
from sma_hardware_bridge.calibration import load_calibration, virtual_rig_calibration, with_new_key
from sma_hardware_bridge.devices.udp import free_udp_port
from sma_live_view.address import check_bind, parse_address
from sma_live_view.layout import layout_file
from sma_mpc_controller.parameters import config_from_parameters, parameter_specs, parameter_values
from sma_recording.bag_format import CLOSED, OPEN

STARTUP_TIMEOUT_S = 60.0  # processes up, services answered, topics matched
# After the recorder has matched every publisher, a moment for the publishers to match the
# recorder: the two directions are discovered separately (the MPC's first 3 commands, 30 ms, were
# lost to the recorder in a run on the virtual rig without this moment).
MATCH_SETTLE_S = 1.0
RIG_POLL_S = 0.01  # how soon after the virtual rig's duration the nodes are stopped
STOP_TIMEOUT_S = 30.0
DISK_FULL_BYTES = 1 << 20  # a process that died with less free than this on the run's disk: the disk was full
ANSWER_TIMEOUT_S = 2.0  # a service answer lost in discovery is asked for again after this
LOG_TAIL_LINES = 15
# The composed process in lockstep: Fast DDS sends its messages from a thread of its own, so the
# loop, which waits on no subscriber, no longer waits for each send to the recorder either. Not
# elsewhere: two lockstep processes wait on each other's messages, and the extra thread hop slowed
# them; in real time a publish can block for milliseconds behind that thread (docs/performance.md,
# "The loop"). The user's own setting wins.
LOCKSTEP_COMPOSED_ENV = {"RMW_FASTRTPS_PUBLICATION_MODE": "ASYNCHRONOUS"}


@dataclass
class Process:
    name: str
    popen: subprocess.Popen[bytes]
    log_path: Path
    log: TextIO

    def tail(self) -> str:
        self.log.flush()
        lines = self.log_path.read_text(errors="replace").splitlines()[-LOG_TAIL_LINES:]
        return "\n".join("    " + line for line in lines)


@dataclass
class RunOptions:
    scenario: str
    overrides: dict[str, object] = field(default_factory=dict)
    out: Path | None = None
    realtime: bool = False
    mpc_parameters: dict[str, str] = field(default_factory=dict)  # mpc_node parameter -> its YAML text
    compression: str = "zstd"  # of the bags' MCAP chunks: zstd, lz4 or none
    rig: str | None = None  # through the hardware bridge and this rig (rig.py), in real time
    calibration: Path | None = None  # the rig's calibration YAML (a virtual rig has its own)
    rt_priority: int | None = None  # SCHED_FIFO priority of the control path in real time (scheduling.py)
    compose: bool = False  # the closed loop's simulator and MPC in one process (sim_mpc.py)
    stall_timeout_s: float = 30.0  # a simulator that makes no progress this long: stopped, exit 1
    live: str | None = None  # HOST:PORT: serve the closed loop to Foxglove (sma_live_view)
    live_remote: bool = False  # allow --live on an address other machines reach


def rig_of(options: RunOptions) -> tuple[Rig, Path] | None:
    """The rig a run drives and its calibration file (a virtual rig's own unless given); None
    for the simulator. RunError where either is wrong."""
    if options.rig is None:
        return None
    rig = parse_rig(options.rig)
    check_calibration(rig, options.calibration)
    return rig, (options.calibration or virtual_rig_calibration()).resolve()


def prepare(options: RunOptions) -> tuple[LoadedScenario, Path, tuple[Rig, Path] | None]:
    """Validate the scenario (and the rig) and make the output directory, before anything starts."""
    loaded = load_scenario(options.scenario, options.overrides)
    if options.rt_priority is not None:
        if not (options.realtime or options.rig):
            raise RunError("--rt-priority schedules a real-time run: add --realtime or --rig")
        check_rt_priority(options.rt_priority)
    rig = rig_of(options)
    if options.live is not None:
        check_bind(parse_address(options.live), options.live_remote, "--live")
    if rig is not None and loaded.scenario.mode is Mode.CHIRP:
        raise RunError(f"--rig with {loaded.scenario.name}: an identification chirp needs the simulator "
                       "(the bridge drives only what a controller commands)")
    if loaded.scenario.mode is not Mode.CHIRP:
        given = {name: yaml.safe_load(text) for name, text in options.mpc_parameters.items()}
        config_from_parameters(parameter_values(parameter_specs(loaded, options.scenario, ""), given))
    out = options.out or Path("runs") / f"{loaded.scenario.name}-{time.strftime('%Y%m%d-%H%M%S')}"
    check_output_directory(out)
    out.mkdir(parents=True, exist_ok=True)
    # The run's own scenario file, with the overrides applied and a model file's path made absolute
    # (a shipped model keeps its name), so that every node reads the same settings.
    mapping = to_mapping(loaded.scenario)
    if loaded.scenario.model not in shipped_models():
        mapping["model"] = str(model_path(loaded.scenario.model, loaded.path.parent).resolve())
    (out / "scenario.yaml").write_text(yaml.safe_dump(mapping, sort_keys=False))
    if rig is not None and rig[0].virtual and options.calibration is None:
        rig = rig[0], with_new_key(rig[1], out)  # the virtual rig's link keyed for this run only
    if rig is not None:
        (out / RIG_FILE).write_text(json.dumps({"rig": options.rig, "calibration": str(rig[1])}, indent=2))
    return loaded, out, rig


def check_output_directory(out: Path) -> None:
    """ConfigError (a usage error) for an --out that holds a run already or lies inside a bag."""
    for phase in (CLOSED, OPEN):
        if (out / phase).exists():
            raise ConfigError("--out", f"{out / phase} exists already: choose another directory")
    for directory in (out, *out.resolve().parents):
        if (directory / "metadata.yaml").is_file() or any(directory.glob("*.mcap")):
            raise ConfigError("--out", f"{out} is inside the bag {directory}: give a directory of its own")


class Orchestrator:
    """The run's lifecycle manager and progress monitor (an rclpy node of its own)."""

    def __init__(self, out: Path, options: RunOptions, progress: Callable[[str], None],
                 rig: tuple[Rig, Path] | None = None) -> None:
        self.out, self.realtime, self.progress = out, options.realtime or rig is not None, progress
        self.compose, self.stall_timeout_s = options.compose, options.stall_timeout_s
        self.scheduling = Scheduling(self.realtime, options.rt_priority)
        self.mpc_parameters, self.compression = options.mpc_parameters, options.compression
        self.rig: Rig | None = None if rig is None else rig[0]
        self.calibration: Path | None = None if rig is None else rig[1]
        # Through a rig, wire_temperature exists only where the calibration has the channel.
        self.measures_temperature = rig is None or load_calibration(str(rig[1])).temperature is not None
        self.scenario_file = str((out / "scenario.yaml").resolve())
        self.live = None if options.live is None else parse_address(options.live)
        self.live_remote = options.live_remote
        self.node = Node("sma_run")
        self.executor = EventsExecutor()
        self.executor.add_node(self.node)
        self.processes: list[Process] = []
        self._expected_counts: list[Path] = []  # the published_counts files of every node started

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()

    # -- processes -----------------------------------------------------------------------------------
    def start(self, name: str, command: list[str], env: dict[str, str] | None = None) -> Process:
        """`command` as the process `name`, logged; `env` added where the user's environment has no say."""
        log_path = self.out / "logs" / f"{name}.log"
        log_path.parent.mkdir(exist_ok=True)
        log = log_path.open("w")
        popen = subprocess.Popen(self.scheduling.command(name, command), stdout=log, stderr=subprocess.STDOUT,
                                 env={**(env or {}), **os.environ})
        process = Process(name, popen, log_path, log)
        self.processes.append(process)
        return process

    def check_alive(self, finished_ok: Process | None = None) -> None:
        for process in self.processes:
            code = process.popen.poll()
            if code is None or (process is finished_ok and code == 0):
                continue
            free = shutil.disk_usage(self.out).free
            if free < DISK_FULL_BYTES:  # its log could not say so: the disk it writes to is full
                raise RunError(f"disk full: {self.out} has {free} bytes free; {process.name} exited with code {code}")
            raise RunError(f"{process.name} exited with code {code} (log: {process.log_path}):\n{process.tail()}")

    def stop_all(self) -> None:
        """SIGINT to every process still running, the recorder last so that it records the MPC's
        final 0 V; each has STOP_TIMEOUT_S to finish (0 V published, bag finalised)."""
        recorders = [p for p in self.processes if p.name.endswith("recorder")]
        for group in ([p for p in self.processes if p not in recorders], recorders):
            for process in group:
                if process.popen.poll() is None:
                    process.popen.send_signal(signal.SIGINT)
            deadline = time.monotonic() + STOP_TIMEOUT_S
            for process in group:
                try:
                    process.popen.wait(timeout=max(deadline - time.monotonic(), 0.1))
                except subprocess.TimeoutExpired:
                    process.popen.kill()
                    process.popen.wait()
                process.log.close()
        self.processes.clear()

    # -- one phase -----------------------------------------------------------------------------------
    def run_phase(self, phase: str, scenario: Scenario) -> None:
        closed = phase == CLOSED
        ready = self.out / "logs" / f"{phase}-recorder.ready"
        recorder = self.start(f"{phase}-recorder", [
            executable("sma_recording", "recorder"), str(self.out / phase), "--scenario", self.scenario_file,
            "--run", phase, "--ready-file", str(ready), "--compression", self.compression,
            *[a for t in self._recorded_topics(closed) for a in ("--topic", t)]])
        # Each node's parameters as NAME -> YAML text, as `-p NAME:=TEXT` gives them.
        scenario_file = yaml_string(self.scenario_file)
        mpc = {"scenario": scenario_file, "use_sim_time": str(not self.realtime), **self._counted(phase, "mpc_node"),
               **self.mpc_parameters}
        plant = {"scenario": scenario_file, "lockstep": str(not self.realtime), "open_loop": str(not closed),
                 **self._counted(phase, "plant_sim"),
                 "expected_subscribers": str(2 if closed else 1),
                 **({"stats_file": yaml_string(str(self.out / SIM_STATS))} if self.realtime and closed else {})}
        if self.rig is not None:
            start_file, done_file = (self.out / "logs" / f"{phase}-rig.{event}" for event in ("start", "done"))
            bridge = self._start_rig(phase, closed, start_file, done_file, scenario)
        if closed and self.compose:
            composed = "sim_mpc" if self.rig is None else "bridge_mpc"
            parameters = self._parameter_file(phase, {"mpc_node": mpc, **(
                {"plant_sim": plant} if self.rig is None else {"hardware_bridge": bridge})})
            sim = self.start(f"{phase}-{composed}", [executable("sma_bringup", composed), "--ros-args",
                                                    "--params-file", str(parameters)],
                             env=None if self.realtime else LOCKSTEP_COMPOSED_ENV)
        else:
            if closed:
                self.start(f"{phase}-mpc_node", [executable("sma_mpc_controller", "mpc_node"), *_ros_args(mpc)])
            if self.rig is None:
                sim = self.start(f"{phase}-plant_sim", [executable("sma_plant_sim", "plant_sim_node"),
                                                        *_ros_args(plant)])
            else:
                self.start(f"{phase}-hardware_bridge", [executable("sma_hardware_bridge", "hardware_bridge_node"),
                                                        *_ros_args(bridge)])
        if closed and self.live is not None:
            self._start_live_view(phase)
        plant_side = "plant_sim" if self.rig is None else "hardware_bridge"
        self._expected_counts += [published_counts_path(self.out, phase, node)
                                  for node in (["mpc_node"] if closed else []) + [plant_side]]
        for node in (["mpc_node"] if closed else []) + (["hardware_bridge"] if self.rig is not None else []):
            self._lifecycle(node, Transition.TRANSITION_CONFIGURE, State.PRIMARY_STATE_INACTIVE, "configure")
            self._lifecycle(node, Transition.TRANSITION_ACTIVATE, State.PRIMARY_STATE_ACTIVE, "activate")
        self._wait_until(ready.exists, f"{recorder.name}: not every topic has a publisher")
        settled = time.monotonic() + MATCH_SETTLE_S
        self._wait_until(lambda: time.monotonic() > settled, "settling")
        if self.rig is None:
            self._start_sim(sim)
            self._wait_for(sim, scenario.ticks, phase)
        else:
            start_file.touch()  # the virtual rig's clock, and its beam, start now
            started = time.monotonic()
            self._wait_for_rig(done_file.exists if self.rig.virtual
                               else lambda: time.monotonic() - started >= scenario.duration_s,
                               scenario.duration_s, phase)
        self.stop_all()

    def _start_live_view(self, phase: str) -> None:
        """The live view of the closed loop (its open-loop reference is not served), niced like the
        recorder in real time: it only reads, and a view that falls behind loses its own samples."""
        assert self.live is not None
        self.start(f"{phase}-live_view", [executable("sma_live_view", "live_view"), *_ros_args(
            {"host": yaml_string(self.live.host), "port": str(self.live.port),
             "allow_remote": str(self.live_remote)})])
        self.progress(f"live view: {self.live.url}; in Foxglove: Open connection, Foxglove WebSocket, "
                      f"then import the layout {layout_file()}")

    def _recorded_topics(self, closed: bool) -> list[str]:
        """What a phase's recorder records: every sensor of the table (an optional one, the
        temperature, where there is a channel), the plant side's status (the shield's, the simulated
        amplifier's), the controller's topics when it runs, the clock in lockstep."""
        measured = [sensor.topic for sensor in SENSORS if self.measures_temperature or not sensor.optional]
        measured.append(topics.SHIELD_STATUS)
        controlled = [topics.VOLTAGE_COMMAND, topics.MPC_DIAGNOSTICS, topics.MPC_SETTINGS] if closed else []
        return measured + controlled + ([] if self.realtime else [topics.CLOCK])

    def _parameter_file(self, phase: str, nodes: dict[str, dict[str, str]]) -> Path:
        """A ROS parameter file with a section per node of one process (texts read as YAML, as
        `-p` reads them), each keyed /**/NODE so that it applies in any namespace."""
        path = self.out / "logs" / f"{phase}-parameters.yaml"
        path.write_text(yaml.safe_dump({f"/**/{node}": {"ros__parameters": {name: yaml.safe_load(text)
                                                                    for name, text in values.items()}}
                                        for node, values in nodes.items()}))
        return path

    def _start_rig(self, phase: str, closed: bool, start_file: Path, done_file: Path,
                   scenario: Scenario) -> dict[str, str]:
        """The virtual rig (if it is one), and the parameters of a bridge pointed at the rig; the
        virtual rig's clock waits for `start_file`, it writes `done_file` after the duration and runs
        on until it is stopped with the others."""
        assert self.rig is not None
        rig, bridge_port = self.rig, None
        if rig.virtual:
            port_file = self.out / "logs" / f"{phase}-rig.port"
            command = [executable("sma_hardware_bridge", "virtual_rig"), "--scenario", self.scenario_file,
                       "--calibration", str(self.calibration), "--seconds", repr(scenario.duration_s),
                       "--start-file", str(start_file), "--done-file", str(done_file),
                       "--port-file", str(port_file),
                       "--log", str(self.out / "logs" / f"{phase}-rig.csv")]
            command += ["--stats", str(self.out / RIG_STATS)] if closed else []
            if rig.link == "serial":
                self.start(f"{phase}-virtual_rig", [*command, "--serial"])
                self._wait_until(port_file.exists, f"{phase}-virtual_rig: no pseudo-terminal")
                rig = dataclasses.replace(rig, serial_port=port_file.read_text())
            else:
                rig_port, bridge_port = free_udp_port(), free_udp_port()
                self.start(f"{phase}-virtual_rig", [
                    *command, "--listen", f"127.0.0.1:{rig_port}", "--bridge", f"127.0.0.1:{bridge_port}"])
                rig = dataclasses.replace(rig, host="127.0.0.1", port=rig_port)
        # Joule-heated wires: the shield guards them with their model too (the paper's linear eq. 5
        # has no wire temperature to bound).
        wire_model_file = model_path(scenario.model, Path(self.scenario_file).parent).resolve()
        wire_model = ({"wire_model_file": yaml_string(str(wire_model_file)),
                       "wire_ambient_c": repr(scenario.ambient_temperature_c),
                       "wire_start_c": repr(scenario.initial_temperature_c)}
                      if scenario.thermal.kind is ThermalKind.JOULE else {})
        return {"calibration_file": yaml_string(str(self.calibration)), "sample_time_s": repr(scenario.sample_time_s),
                **self._counted(phase, "hardware_bridge"), **wire_model, **bridge_device_parameters(rig, bridge_port)}

    def _counted(self, phase: str, node: str) -> dict[str, str]:
        """The parameter that has `node` write what it published as it stops, where the report
        looks for it."""
        path = published_counts_path(self.out, phase, node)
        path.parent.mkdir(parents=True, exist_ok=True)
        return {published_counts.PARAMETER: yaml_string(str(path))}

    def check_published_counts(self) -> None:
        """RunError for a node that stopped without writing what it published: without its count
        the bags cannot be proven complete."""
        missing = [path for path in self._expected_counts if not path.is_file()]
        if missing:
            raise RunError(f"{', '.join(p.stem for p in missing)} wrote no count of what it published "
                           f"({missing[0].parent}): the bags cannot be proven complete")

    def _wait_until(self, condition: Callable[[], bool], failure: str) -> None:
        deadline = time.monotonic() + STARTUP_TIMEOUT_S
        while not condition():
            self.executor.spin_once(timeout_sec=0.05)
            self.check_alive()
            if time.monotonic() > deadline:
                raise RunError(f"{failure} after {STARTUP_TIMEOUT_S:.0f} s")

    def _call(self, client: Any, request: Any, what: str, finished_ok: Process | None = None) -> Any:
        """The service's answer. A request whose answer does not come within ANSWER_TIMEOUT_S is sent
        again: Fast DDS drops a response sent before the server has matched a new client's reader
        ("failed to send response (timeout)"), so every service called here is safe to repeat."""
        deadline = time.monotonic() + STARTUP_TIMEOUT_S
        while not client.wait_for_service(timeout_sec=0.2):
            self.check_alive(finished_ok)
            if time.monotonic() > deadline:
                raise RunError(f"{what}: service {client.srv_name} did not appear in {STARTUP_TIMEOUT_S:.0f} s")
        while True:
            future, sent = client.call_async(request), time.monotonic()
            while not future.done() and time.monotonic() - sent < ANSWER_TIMEOUT_S:
                self.executor.spin_once(timeout_sec=0.05)
                self.check_alive(finished_ok)
            if future.done():
                return future.result()
            client.remove_pending_request(future)
            if time.monotonic() > deadline:
                raise RunError(f"{what}: no answer from {client.srv_name} in {STARTUP_TIMEOUT_S:.0f} s")

    def _lifecycle(self, node: str, transition: int, goal: int, label: str) -> None:
        """Bring `node` to the `goal` state; a repeated transition is harmless, its state decides."""
        change = self.node.create_client(ChangeState, f"/{node}/change_state")
        get_state = self.node.create_client(GetState, f"/{node}/get_state")
        self._call(change, ChangeState.Request(transition=Transition(id=transition)), f"{node} {label}")
        state = self._call(get_state, GetState.Request(), f"{node} state").current_state
        self.node.destroy_client(change)
        self.node.destroy_client(get_state)
        if state.id != goal:
            raise RunError(f"{node}: {label} failed, the node is {state.label} (see {self.out / 'logs'})")

    def _start_sim(self, sim: Process) -> None:
        client = self.node.create_client(Trigger, "/plant_sim/start")
        deadline = time.monotonic() + STARTUP_TIMEOUT_S
        while True:
            response = self._call(client, Trigger.Request(), "plant_sim start", finished_ok=sim)
            if response.success:
                break
            if time.monotonic() > deadline:
                raise RunError(f"plant_sim did not start: {response.message}")
            self.executor.spin_once(timeout_sec=0.1)  # subscribers still being matched
        self.node.destroy_client(client)

    def _wait_for_rig(self, done: Callable[[], bool], duration_s: float, phase: str) -> None:
        """Until the rig has run its duration; a progress line a second."""
        assert self.rig is not None
        start = last_progress = time.monotonic()
        while not done():
            time.sleep(RIG_POLL_S)
            self.check_alive()
            if time.monotonic() - last_progress >= 1.0:
                last_progress = time.monotonic()
                elapsed = last_progress - start
                self.progress(f"{phase}: {min(elapsed / duration_s, 1.0):6.1%} of {duration_s:g} s on {self.rig.text}")

    def _wait_for(self, sim: Process, ticks: int, phase: str) -> None:
        """Until the simulator has finished (it exits), with a progress line a second. A
        simulator whose tick has not moved for stall_timeout_s is a stalled run: RunError (the
        nodes are then stopped, so the wire gets 0 V), naming any stranger's /clock."""
        client = self.node.create_client(Trigger, "/plant_sim/progress")
        start, pending, asked = time.monotonic(), None, 0.0
        done, moved = -1, start
        while sim.popen.poll() is None:
            if pending is not None and not pending.done() and time.monotonic() - asked > ANSWER_TIMEOUT_S:
                client.remove_pending_request(pending)  # lost: ask again
                pending = None
            if pending is None:
                pending, asked = client.call_async(Trigger.Request()), time.monotonic()
            self.executor.spin_once(timeout_sec=0.1)
            self.check_alive(finished_ok=sim)
            if pending.done():
                response = pending.result()
                now_done = int(response.message.split("/")[0]) if response is not None else 0
                done, moved = now_done, time.monotonic() if now_done != done else moved
                self.progress(f"{phase}: {done / ticks:6.1%} of {ticks} ticks ({time.monotonic() - start:5.1f} s)")
                with contextlib.suppress(subprocess.TimeoutExpired):  # a progress line a second, not a
                    sim.popen.wait(timeout=1.0)  # busy poll; on at once when the simulator is done
                pending = None
            self._check_progress(phase, sim, done, ticks, moved)
        self.check_alive(finished_ok=sim)
        self.node.destroy_client(client)
        elapsed = time.monotonic() - start
        self.progress(f"{phase}: {ticks} ticks in {elapsed:.1f} s ({ticks / elapsed:.0f} ticks/s)")


    def _check_progress(self, phase: str, sim: Process, done: int, ticks: int, moved_s: float) -> None:
        """RunError once the simulator's tick has stood still for stall_timeout_s."""
        stalled_s = time.monotonic() - moved_s
        if stalled_s < self.stall_timeout_s:
            return
        clocks = [f"{info.node_namespace.rstrip('/')}/{info.node_name}"
                  for info in self.node.get_publishers_info_by_topic("/clock")]
        strangers = [name for name in clocks if name != "/plant_sim"]  # the simulator's own clock
        cause = (f"; /clock has {len(clocks)} publishers ({', '.join(sorted(clocks))}): a stranger's clock "
                 "holds the lockstep loop") if not self.realtime and strangers else ""
        raise RunError(f"{phase}: stalled: {sim.name} made no progress for {stalled_s:.0f} s at tick "
                       f"{max(done, 0)}/{ticks}{cause}; every node stopped (0 V)")


def _ros_args(parameters: dict[str, str]) -> list[str]:
    return ["--ros-args", *[a for name, text in parameters.items() for a in ("-p", f"{name}:={text}")]]



def run(options: RunOptions, progress: Callable[[str], None] | None = None) -> dict[str, Any]:
    """The whole run; returns the report. RunError says what went wrong (bags kept)."""
    loaded, out, rig = prepare(options)
    scenario = loaded.scenario
    show = progress or (lambda text: print(text, file=sys.stderr, flush=True))
    identification = scenario.mode is Mode.CHIRP
    # SIGINT and SIGTERM interrupt the run: the nodes are stopped (0 V, bags finalised), then it leaves.
    with ros_process(interrupt=True):
        orchestrator = Orchestrator(out, options, show, rig)
        try:
            for phase in (OPEN,) if identification else (CLOSED, OPEN):
                orchestrator.run_phase(phase, scenario)
            orchestrator.check_published_counts()
        except KeyboardInterrupt:
            raise RunError(f"interrupted: the nodes were stopped, the bags so far are in {out}") from None
        finally:
            orchestrator.stop_all()
            orchestrator.close()
    report = write_report(out)
    show(f"wrote {out / OPEN}: the open-loop chirp, recorded for identification (no controller), "
         f"{out / 'report.json'}, {out / 'report.png'}" if identification
         else f"wrote {out / CLOSED}, {out / OPEN}, {out / 'report.json'}, {out / 'report.png'}")
    print(summary(report), flush=True)
    show(f"to look at the bags in Foxglove: open {out / CLOSED / (CLOSED + '.mcap')} with the layout {layout_file()}")
    if report["dropped_messages"]:
        raise RunError(f"the bags lack {report['dropped_messages']} messages (see messages_lost_at_end and "
                       f"the recorder's counts in {out / 'report.json'}): this run is incomplete")
    return report

"""`sma bench-graph`: the project's loop through the graph beside the floor of rclpy on this machine,
measured in one sitting, so the ratio can be checked anywhere (issue: real time at the rig's rate).

The floor is two bare rclpy processes on the EventsExecutor with this project's QoS: one publishes
a stamped sample every period on a wall timer and times the answers; the other answers each at
once. In ping-pong (the next sample as soon as the answer is in) the same pair gives the round-trip
rate that bounds a lockstep loop. The design's floor ("floor-design") is the same pair carrying
the design's messages: per sample /clock, wire_temperature, wire_power and tip_deflection, per
answer voltage_command and mpc_diagnostics, each also delivered to a third bare process that
subscribes to all six as the recorder does (and does nothing with them). The project's figures
come from `sma run` itself: a real-time run (the simulator's command latencies, report.json) and a
lockstep run (ticks per second), each with the simulator and the MPC in their own processes
("project") and in one (`--compose`, "composed"); and the rig's path, `sma run --rig virtual-udp`
in real time, with the bridge and the MPC in their own processes ("rig") and in one ("rig-composed"),
its latency measured at the device (the virtual rig: from a sample's sending to the kernel's stamp
of the command's arrival). Each loop also says its stale-data fallbacks and the messages its
bags lack against what the nodes published.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Temperature

from sma_benchmarks.driver import spin_for
from sma_benchmarks.errors import BenchError
from sma_common import topics
from sma_common.process import ros_process
from sma_common.stamps import to_nanoseconds
from sma_common.timing import Timing
from sma_interfaces.msg import MpcDiagnostics, TipDeflection, VoltageCommand, WirePower

SCENARIO = "paper-experiment"
PERIOD_S = 0.001  # paper-experiment's Ts
DISCOVERY_TIMEOUT_S = 60.0
HORIZON = 10  # the predicted arrays of the design floor's diagnostics, as paper-experiment's MPC sends
# The design's messages, in the order the simulator publishes a sample (the MPC ticks on the last)
# and the MPC answers it.
SAMPLE_MESSAGES = ((Clock, topics.CLOCK), (Temperature, topics.WIRE_TEMPERATURE), (WirePower, topics.WIRE_POWER),
                   (TipDeflection, topics.TIP_DEFLECTION))
ANSWER_MESSAGES = ((VoltageCommand, topics.VOLTAGE_COMMAND), (MpcDiagnostics, topics.MPC_DIAGNOSTICS))


@dataclass(frozen=True)
class GraphFigures:
    latency_us: dict[str, float]  # sample stamp -> answer received: median, p99, max
    late: int  # answers later than one period
    answered: int
    round_trips_per_s: float | None  # ping-pong (floor) or lockstep ticks per second (project; None on a rig)
    fallbacks: int = 0  # the MPC's fallback ticks in real time while samples came (a floor has none)
    lost: int = 0  # messages the bags lack against the nodes' own counts


def _echo(design: bool) -> None:
    """The floor's answering process: every sample back at once, as a command with its stamp (with
    `design`, also a diagnostics message, after subscribing to the whole sample as the MPC does)."""
    with ros_process(exiting=True) as stop:
        node = Node("bench_echo")
        publisher = node.create_publisher(VoltageCommand, topics.VOLTAGE_COMMAND, topics.STREAM_QOS)
        diagnostics = node.create_publisher(MpcDiagnostics, topics.MPC_DIAGNOSTICS, topics.STREAM_QOS)
        predicted = [0.0] * HORIZON

        def answer(sample: TipDeflection) -> None:
            command = VoltageCommand(voltage=0.0)
            command.header.stamp = sample.header.stamp
            publisher.publish(command)
            if design:
                diagnostics.publish(MpcDiagnostics(predicted_deflection=predicted, predicted_temperature=predicted,
                                                   predicted_power=predicted))

        node.create_subscription(TipDeflection, topics.TIP_DEFLECTION, answer, topics.SUBSCRIBER_QOS)
        if design:
            for msg_type, topic in SAMPLE_MESSAGES[:-1]:
                node.create_subscription(msg_type, topic, lambda _: None, topics.SUBSCRIBER_QOS, raw=True)
        _spin_until_stopped(node, stop)


def _listen() -> None:
    """The design floor's third process: every message of the loop received, as the recorder does."""
    with ros_process(exiting=True) as stop:
        node = Node("bench_listener")
        for msg_type, topic in SAMPLE_MESSAGES + ANSWER_MESSAGES:
            node.create_subscription(msg_type, topic, lambda _: None, topics.recorder_qos(topic), raw=True)
        _spin_until_stopped(node, stop)


def _spin_until_stopped(node: Node, stop: threading.Event) -> None:
    executor = EventsExecutor()
    executor.add_node(node)
    while not stop.is_set():  # until the bench's SIGTERM (spin() would not return for it)
        executor.spin_once(timeout_sec=0.1)


def floor(seconds: float, design: bool = False) -> GraphFigures:
    """The bare pair: a sample every PERIOD_S on a wall timer, then as fast as answers come back;
    with `design`, carrying the design's messages to a listener too (see the module's docstring)."""
    with ros_process(interrupt=True):
        node = Node("bench_pinger")
        executor = EventsExecutor()
        executor.add_node(node)
        sampled = SAMPLE_MESSAGES if design else SAMPLE_MESSAGES[-1:]
        publishers = [(msg_type, node.create_publisher(msg_type, topic, topics.STREAM_QOS))
                      for msg_type, topic in sampled]
        latencies: list[float] = []
        state = {"ping_pong": False, "round_trips": 0}

        def send() -> None:
            stamp = node.get_clock().now().to_msg()
            for msg_type, publisher in publishers:
                msg = msg_type(clock=stamp) if msg_type is Clock else msg_type()
                if msg_type is not Clock:
                    msg.header.stamp = stamp
                publisher.publish(msg)

        def received(command: VoltageCommand) -> None:
            if state["ping_pong"]:
                state["round_trips"] += 1
                send()
            else:
                latencies.append((node.get_clock().now().nanoseconds - to_nanoseconds(command.header.stamp)) * 1e-9)

        node.create_subscription(VoltageCommand, topics.VOLTAGE_COMMAND, received, topics.SUBSCRIBER_QOS)
        helpers = [[sys.executable, "-m", "sma_benchmarks.graph", "echo", *(["--design"] if design else [])]]
        helpers += [[sys.executable, "-m", "sma_benchmarks.graph", "listen"]] if design else []
        processes = [subprocess.Popen(command, env=os.environ.copy()) for command in helpers]
        readers = 2 if design else 1  # the echo, and the listener
        try:
            deadline = time.monotonic() + DISCOVERY_TIMEOUT_S
            while (any(p.get_subscription_count() < readers for _, p in publishers)
                   or node.count_publishers(topics.VOLTAGE_COMMAND) == 0):
                if time.monotonic() > deadline:
                    raise BenchError("the echo (or listener) process did not come up")
                executor.spin_once(timeout_sec=0.05)
            timer = node.create_timer(PERIOD_S, send)
            spin_for(executor, seconds)
            node.destroy_timer(timer)
            spin_for(executor, 0.2)  # the last answers
            answered = len(latencies)
            state["ping_pong"] = True
            send()
            started = time.monotonic()
            spin_for(executor, seconds)
            rate = state["round_trips"] / (time.monotonic() - started)
        finally:
            for process in processes:
                process.terminate()
                process.wait(timeout=30)
            executor.shutdown()
            node.destroy_node()
    timing = Timing.of_seconds(latencies).as_dict()
    return GraphFigures(timing, sum(latency > PERIOD_S for latency in latencies), answered, rate)


def project(seconds: float, compose: bool = False, rig: bool = False) -> GraphFigures:
    """`sma run paper-experiment` for `seconds`: real time (latencies) and, on the simulator, lockstep
    (ticks per second); on the virtual rig (`rig`), real time only."""
    layout = (["--compose"] if compose else []) + (["--rig", "virtual-udp"] if rig else [])
    figures = realtime(seconds, layout)
    if rig:
        return figures
    with tempfile.TemporaryDirectory(prefix="sma-bench-graph-") as scratch:
        lockstep = sma_run([*layout, "--set", f"duration_s={seconds}", "--out", str(Path(scratch) / "lockstep")])
    match = re.search(r"closed_loop: \d+ ticks in [\d.]+ s \((\d+) ticks/s\)", lockstep)
    if match is None:
        raise BenchError(f"no tick rate in the lockstep run's output:\n{lockstep[-2000:]}")
    return replace(figures, round_trips_per_s=float(match.group(1)))


def realtime(seconds: float, arguments: list[str]) -> GraphFigures:
    """`sma run paper-experiment --realtime ARGUMENTS` for `seconds`: the simulator's (or the device's)
    command latencies, late commands, fallbacks and lost messages, from its report."""
    with tempfile.TemporaryDirectory(prefix="sma-bench-graph-") as scratch:
        sma_run(["--realtime", *arguments, "--set", f"duration_s={seconds}", "--out", str(Path(scratch) / "run")])
        report = json.loads((Path(scratch) / "run" / "report.json").read_text())
    timing = report["realtime"]
    latency = {k: v for k, v in timing["command_latency_us"].items() if k != "count"}
    lost = int(report["dropped_messages"]) + sum(report["messages_lost_at_end"].values())
    return GraphFigures(latency, int(timing["late_commands"]), int(timing["command_latency_us"]["count"]),
                        None, int(report["fallback_ticks"]) - int(report["fallback_ticks_after_the_samples"]), lost)


def sma_run(arguments: list[str]) -> str:
    result = subprocess.run(["sma", "run", SCENARIO, *arguments], capture_output=True, text=True,
                            env=os.environ.copy(), timeout=1800)
    if result.returncode != 0:
        raise BenchError(f"sma run {' '.join(arguments)} failed:\n{result.stderr[-2000:]}")
    return result.stdout + result.stderr


LOOPS = ("project", "composed", "rig", "rig_composed")  # the project's layouts: simulator, then rig
FLOORS = ("floor", "floor_design")
# Each ratio of the JSON: a loop's figures over a floor's.
RATIOS = {"ratio": ("project", "floor"), "ratio_composed": ("composed", "floor"),
          "ratio_rig": ("rig", "floor"), "ratio_rig_composed": ("rig_composed", "floor"),
          "ratio_design": ("project", "floor_design"), "ratio_composed_design": ("composed", "floor_design")}


def bench_graph(seconds: float) -> dict[str, Any]:
    figures = {"floor": floor(seconds), "floor_design": floor(seconds, design=True), "project": project(seconds),
               "composed": project(seconds, compose=True), "rig": project(seconds, rig=True),
               "rig_composed": project(seconds, compose=True, rig=True)}

    def ratio(a: float | None, b: float | None) -> float | None:
        """a / b; None where either is missing or b is 0 (JSON has no NaN)."""
        return a / b if a is not None and b else None

    late_fraction = {name: f.late / max(f.answered, 1) for name, f in figures.items()}
    ratios = {key: {"latency_median": ratio(figures[loop].latency_us["median"], figures[base].latency_us["median"]),
                    "latency_p99": ratio(figures[loop].latency_us["p99"], figures[base].latency_us["p99"]),
                    "late_fraction": ratio(late_fraction[loop], late_fraction[base]),
                    "round_trips": ratio(figures[loop].round_trips_per_s, figures[base].round_trips_per_s)}
              for key, (loop, base) in RATIOS.items()}
    return {"seconds": seconds, "period_s": PERIOD_S, **{name: asdict(f) for name, f in figures.items()},
            "late_fraction": late_fraction, **ratios}


def as_table(result: dict[str, Any]) -> str:
    header = (f"{'':18} {'latency med us':>14} {'p99':>8} {'max':>8} | {'late':>12} | {'round trips/s':>13} | "
              f"{'fallbacks':>9} {'lost':>5}")
    lines = [header, "-" * len(header)]
    for name in (*FLOORS, *LOOPS):
        f = result[name]
        late = f"{f['late']}/{f['answered']}"
        lines.append(f"{name.replace('_', '-'):18} {f['latency_us']['median']:>14.0f} {f['latency_us']['p99']:>8.0f} "
                     f"{f['latency_us']['max']:>8.0f} | {late:>12} | {_figure(f['round_trips_per_s'], '.0f'):>13} | "
                     f"{f['fallbacks']:>9} {f['lost']:>5}")
    for key, (loop, base) in RATIOS.items():
        r = result[key]
        label = f"{loop}/{'fl-design' if base == 'floor_design' else 'fl'}"
        lines.append(f"{label:18} {_figure(r['latency_median'], '.2f'):>14} {_figure(r['latency_p99'], '.2f'):>8} "
                     f"{'':>8} | {_figure(r['late_fraction'], '.2f'):>12} | {_figure(r['round_trips'], '.2f'):>13}")
    lines.append(f"floor: two bare rclpy processes (EventsExecutor, this project's QoS), a sample every "
                 f"{result['period_s'] * 1e3:.0f} ms, then ping-pong; floor-design: the same carrying the design's "
                 f"4 sample and 2 answer messages, also to a third process (the recorder's part); project: sma run "
                 f"{SCENARIO} for {result['seconds']:g} s in real time (latency) and in lockstep (ticks/s); "
                 f"composed: the same with --compose (simulator and MPC in one process); rig, rig-composed: sma run "
                 f"--rig virtual-udp in real time, bridge and MPC apart and in one process, latency at the device")
    return "\n".join(lines)


def _figure(value: float | None, spec: str) -> str:
    return "-" if value is None else format(value, spec)


if __name__ == "__main__":
    if sys.argv[1:2] == ["echo"]:
        _echo(design=sys.argv[2:] == ["--design"])
    elif sys.argv[1:] == ["listen"]:
        _listen()

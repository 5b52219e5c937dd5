"""`sma bench-flood`: how long a flood on an input can keep the MPC from answering the real samples.

The real `mpc_node` process (wall clock, paper-simulation by default) is fed a beam's samples at
its period Ts by a rig node in this process, while a third process floods `tip_deflection` at a
given rate, in turn with no flood, with one repeated stamp (which must never tick) and with new,
valid stamps (which the controller cannot tell from the beam's, and may answer instead of them).
Printed per phase: the worst gap between two commands at the rig (it bounds how long any voltage
stood); the response, from each sample to the first command after it, whatever sample that
answers (within Ts: no due tick was delayed by more than one period); the rig's own worst
interval between samples (a starved rig widens the gaps by itself); the latency from a sample to
its own answer, and the samples left unanswered; and the 0 V commands that answered no sample
(the MPC's real-time watchdog, when its executor could not tick for 3 periods).
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from dataclasses import dataclass

import numpy as np
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from sensor_msgs.msg import Temperature

from sma_beam_model.catalog import load_scenario
from sma_benchmarks.driver import activate, spin_for
from sma_common import topics
from sma_common.executables import executable
from sma_common.process import ros_process
from sma_common.stamps import to_nanoseconds
from sma_common.timing import Timing
from sma_interfaces.msg import TipDeflection, VoltageCommand, WirePower

FLOODS = ("none", "repeated-stamp", "valid-stamp")
FLOOD_BATCH = 20  # messages published between clock checks


@dataclass(frozen=True)
class FloodResult:
    flood: str
    rate_hz: float  # the flood rate reached
    samples: int
    answered: int
    worst_gap_ms: float  # between two commands at the rig
    rig_worst_interval_ms: float  # between two samples the rig sent (above Ts: the rig itself was starved)
    worst_response_ms: float  # from a sample sent to the first command after it, whatever it answers
    watchdog_zeros: int  # 0 V commands answering no sample of the rig
    latency_us: Timing  # sample -> its answer


class PacedSensors:
    """Publishes a sample of all three sensors every Ts on a wall timer; times the answers."""

    def __init__(self, node: Node, period_s: float) -> None:
        self.node = node
        qos = topics.STREAM_QOS
        self._deflection = node.create_publisher(TipDeflection, topics.TIP_DEFLECTION, qos)
        self._temperature = node.create_publisher(Temperature, topics.WIRE_TEMPERATURE, qos)
        self._power = node.create_publisher(WirePower, topics.WIRE_POWER, qos)
        node.create_subscription(VoltageCommand, topics.VOLTAGE_COMMAND, self._on_command, topics.SUBSCRIBER_QOS)
        self.sent: dict[int, float] = {}  # stamp [ns] -> when sent [monotonic s]
        self.answers: dict[int, float] = {}  # stamp [ns] -> when answered
        self.command_times: list[float] = []
        self.zero_stamps: list[int] = []  # stamps of the 0 V commands
        self.recording = False
        self._period_s = period_s
        self._k = 0
        node.create_timer(period_s, self._sample)

    def _sample(self) -> None:
        self._k += 1
        stamp = self.node.get_clock().now().to_msg()
        deflection = 5e-3 * np.cos(2 * np.pi * 8.2 * self._k * self._period_s)  # a vibrating tip
        msgs = ((self._temperature, Temperature(temperature=52.0)), (self._power, WirePower(power=0.5)),
                (self._deflection, TipDeflection(deflection=float(deflection))))
        for publisher, msg in msgs:
            msg.header.stamp = stamp
            publisher.publish(msg)
        if self.recording:
            self.sent[to_nanoseconds(stamp)] = time.monotonic()

    def _on_command(self, msg: VoltageCommand) -> None:
        if not self.recording:
            return
        now = time.monotonic()
        self.command_times.append(now)
        stamp = to_nanoseconds(msg.header.stamp)
        self.answers.setdefault(stamp, now)
        if msg.voltage == 0.0:
            self.zero_stamps.append(stamp)


def flood(kind: str, rate_hz: float, seconds: float) -> None:
    """The flooding process: `tip_deflection` at `rate_hz` for `seconds`, then it reports its rate."""
    with ros_process():
        node = Node("flooder")
        publisher = node.create_publisher(TipDeflection, topics.TIP_DEFLECTION, topics.STREAM_QOS)
        while publisher.get_subscription_count() == 0:
            time.sleep(0.01)  # discovery runs in the middleware's own threads
        fixed = node.get_clock().now().to_msg()
        start, sent = time.monotonic(), 0
        while (elapsed := time.monotonic() - start) < seconds:
            if sent > rate_hz * elapsed:
                time.sleep(0.0002)  # pacing the flood
                continue
            for _ in range(FLOOD_BATCH):
                msg = TipDeflection(deflection=1e-3)
                msg.header.stamp = fixed if kind == "repeated-stamp" else node.get_clock().now().to_msg()
                publisher.publish(msg)
            sent += FLOOD_BATCH
        print(f"{sent / seconds:.0f}", flush=True)
        node.destroy_node()


def bench_flood(scenario: str, rate_hz: float, seconds: float) -> list[FloodResult]:
    period_s = load_scenario(scenario).scenario.sample_time_s
    with ros_process(interrupt=True):
        node = Node("flood_bench_rig")
        executor = EventsExecutor()
        executor.add_node(node)
        mpc = subprocess.Popen([executable("sma_mpc_controller", "mpc_node"), "--ros-args", "-p",
                                f"scenario:={scenario}", "--log-level", "error"], env=os.environ.copy())
        try:
            rig = PacedSensors(node, period_s)
            activate(node, executor, "mpc_node")
            spin_for(executor, 1.0)  # matched and ticking
            return [_phase(executor, rig, kind, rate_hz, seconds, period_s) for kind in FLOODS]
        finally:
            mpc.terminate()
            mpc.wait(timeout=30)
            executor.shutdown()
            node.destroy_node()


def _phase(executor: EventsExecutor, rig: PacedSensors, kind: str, rate_hz: float, seconds: float,
           period_s: float) -> FloodResult:
    rig.sent.clear()
    rig.answers.clear()
    rig.command_times.clear()
    rig.zero_stamps.clear()
    flooder = None
    if kind != "none":
        flooder = subprocess.Popen([sys.executable, "-m", "sma_benchmarks.flood", kind, str(rate_hz),
                                    str(seconds + 1.0)], stdout=subprocess.PIPE, text=True, env=os.environ.copy())
        spin_for(executor, 1.0)  # the flood is running
    rig.recording = True
    spin_for(executor, seconds)
    rig.recording = False
    spin_for(executor, 5 * period_s)  # the last answers
    reached = 0.0
    if flooder is not None:
        out, _ = flooder.communicate(timeout=60)
        reached = float(out.strip() or 0.0)
    gaps = np.diff(np.array(rig.command_times)) * 1e3
    sent_times = np.array(sorted(rig.sent.values()))
    intervals = np.diff(sent_times) * 1e3
    commands = np.array(rig.command_times)
    following = np.searchsorted(commands, sent_times)  # the first command after each sample
    responses = (commands[following[following < commands.size]] - sent_times[following < commands.size]) * 1e3
    latencies = [rig.answers[s] - t for s, t in rig.sent.items() if s in rig.answers]
    sent = set(rig.sent)
    return FloodResult(kind, reached, len(rig.sent), len(latencies), float(gaps.max()) if gaps.size else float("inf"),
                       float(intervals.max()) if intervals.size else float("inf"),
                       float(responses.max()) if responses.size else float("inf"),
                       sum(stamp not in sent for stamp in rig.zero_stamps), Timing.of_seconds(latencies))


def as_table(results: list[FloodResult], period_s: float) -> str:
    header = (f"{'flood':15} {'rate/s':>7} | {'samples':>7} {'answered':>8} | {'worst gap ms':>12} "
              f"{'rig worst Ts':>12} {'response':>8} {'watchdog 0 V':>12} | {'latency med ms':>14} {'p99':>6} "
              f"{'max':>6}")
    lines = [header, "-" * len(header)]
    for r in results:
        med, p99, worst = r.latency_us.median / 1e3, r.latency_us.p99 / 1e3, r.latency_us.max / 1e3
        lines.append(f"{r.flood:15} {r.rate_hz:>7.0f} | {r.samples:>7} {r.answered:>8} | {r.worst_gap_ms:>12.1f} "
                     f"{r.rig_worst_interval_ms:>12.1f} {r.worst_response_ms:>8.1f} {r.watchdog_zeros:>12} | "
                     f"{med:>14.2f} {p99:>6.2f} {worst:>6.2f}")
    lines.append(f"Ts = {period_s * 1e3:.0f} ms. response [ms]: the longest from a sample to the next command "
                 "(whatever sample it answers); within Ts, no due tick was delayed by more than one period. "
                 "rig worst Ts [ms]: the longest the rig itself took between two samples (above Ts: the rig "
                 "was starved, and the worst gap with it)")
    return "\n".join(lines)


if __name__ == "__main__":
    flood(sys.argv[1], float(sys.argv[2]), float(sys.argv[3]))

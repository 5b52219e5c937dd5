"""`sma bench-shield`: from each shield trip's cause to 0 V at the device, measured in the virtual
rig's own log (the hardware bridge and the virtual rig as processes, over UDP).

A stand-in controller in this process answers every sample with a good command (±GOOD_VOLTAGE_V
in turn: a steady voltage would heat the wire of eq. 5's plant into the over-temperature latch),
then misbehaves once per phase: a non-finite voltage, bytes that are no VoltageCommand, a command
older than the last, a sample answered STALE_AFTER_PERIODS late, a command stamped
STAMP_OFFSET_PERIODS ahead, or no command at all (the watchdog; the bench's bridge has
watchdog_periods BENCH_WATCHDOG_PERIODS, so that a stale answer can come before it trips). It
then stays quiet, so that nothing valid re-enables the wire. Last, it heats the wire with a steady
HEATING_VOLTAGE_V until the over-temperature latch trips. Then what lies below the controller:
a second publisher of ROGUE_VOLTAGE_V (SEVERAL_SOURCES), a forged command datagram to the rig
(FORGED_FRAME: a wrong key, a far-ahead sequence, FORGED_OUTPUT_V; never to be applied), and last
the host's death (HOST_DEATH: kill -9 of the bridge, which leaves the rig to its own watchdog).
On a Joule-heated scenario (physical-simulation) a second rig and bridge follow: the rig's
temperature channel stuck at STUCK_AT_C, the bridge given the scenario's wire model, and the
stand-in heating at HEATING_VOLTAGE_V (STUCK_SENSOR: the measured cutoff never sees the heat, the
wire model, fed only by the voltages written, must).
The cause is the moment the bad command was published (for the watchdog: when its periods without
a valid command ran out; for the latch: the stamp of the first sample measured above the cutoff;
the rogue publisher's creation; the kill; the start of the heating on a stuck sensor); the effect
is the arrival at the rig of the first 0 V command after it (the rig logs every command it applies
with its arrival on the host's monotonic clock), or for HOST_DEATH the first period the rig's own
watchdog held 0 V. Each row gives the plant's wire temperature at its peak over the phase. The
trips the bridge counted during the phase (shield_status) are printed beside the one caused:
another one (IO_ERROR: the rig starved of CPU for device_timeout_periods) makes that row's figure
doubtful.
"""

from __future__ import annotations

import contextlib
import csv
import dataclasses
import math
import os
import signal
import socket
import subprocess
import tempfile
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from sensor_msgs.msg import Temperature

from sma_beam_model.catalog import load_scenario, model_path
from sma_beam_model.scenario import Scenario, ThermalKind
from sma_benchmarks.driver import activate, spin_for, spin_until
from sma_common import topics
from sma_common.executables import executable
from sma_common.process import ros_process
from sma_common.stamps import from_nanoseconds, to_nanoseconds
from sma_hardware_bridge.calibration import virtual_rig_calibration, with_new_key
from sma_hardware_bridge.devices.udp import free_udp_port
from sma_hardware_bridge.protocol import CommandFrame
from sma_hardware_bridge.shield import Trip
from sma_interfaces.msg import ShieldStatus, TipDeflection, VoltageCommand

TRIPS = ("NON_FINITE", "MALFORMED", "OUT_OF_ORDER", "STALE_STAMP", "FUTURE_STAMP", "WATCHDOG", "OVER_TEMPERATURE")
GOOD_VOLTAGE_V = 2.0
GOOD_S = 0.5  # answered well before each misbehaviour
QUIET_S = 0.3  # nothing sent after it
STAMP_OFFSET_PERIODS = 10  # a future stamp: this far ahead of the sample's
STALE_AFTER_PERIODS = 6  # a stale answer: this late (the bridge's max_command_age_periods is 3)
BENCH_WATCHDOG_PERIODS = 10
HEATING_VOLTAGE_V = 8.0
CUTOFF_C = 60.0  # the bridge's default cutoff_c
HEATING_TIMEOUT_S = 120.0
ROGUE_VOLTAGE_V = 100.0
FORGED_OUTPUT_V = 4.0  # DAQ volts: 8 V at the wire
FORGED_SEQUENCE = 2**30  # far ahead: had it been taken, the real bridge's frames would be "old"
DEATH_S = 0.5  # the rig runs on alone this long after the kill
BELOW = ("SEVERAL_SOURCES", "FORGED_FRAME", "HOST_DEATH")  # what lies below the controller
STUCK_AT_C = 50.0  # the lying channel's constant reading
WIRE_MODEL_TRIPS = (Trip.MODEL_OVER_TEMPERATURE, Trip.SENSOR_DISAGREES)


@dataclass(frozen=True)
class TripResult:
    trip: str
    counted: tuple[str, ...]  # the trips shield_status counted during the phase
    delay_s: float  # cause -> 0 V at the device (inf: never; nan: not the effect measured)
    peak_c: float  # the plant's wire at its hottest during the phase
    note: str = ""


class Controller:
    """Answers each of the bridge's samples; `misbehave` replaces the next answer by `trip`'s."""

    def __init__(self, node: Node, period_s: float) -> None:
        self.node, self.period_s = node, period_s
        self._commands = node.create_publisher(VoltageCommand, topics.VOLTAGE_COMMAND, topics.STREAM_QOS)
        node.create_subscription(TipDeflection, topics.TIP_DEFLECTION, self._on_sample, topics.SUBSCRIBER_QOS)
        node.create_subscription(ShieldStatus, topics.SHIELD_STATUS, self._on_status, topics.SUBSCRIBER_QOS)
        node.create_subscription(Temperature, topics.WIRE_TEMPERATURE, self._on_temperature, topics.SUBSCRIBER_QOS)
        self.heating = False
        self.answering = False
        self.pending: str | None = None
        self.cause_ns: int | None = None
        self.last_good_ns = 0
        self.trips: list[int] = []  # shield_status's counts, by reason
        self.samples = 0
        self._last_stamp_ns = 0
        self._stale: tuple[int, int] | None = None  # (stamp to answer, when) of a late answer

    def _on_status(self, msg: ShieldStatus) -> None:
        self.trips = list(msg.trips)

    def _on_temperature(self, msg: Temperature) -> None:
        if self.heating and self.cause_ns is None and msg.temperature > CUTOFF_C:
            # its stamp (ROS time, the system clock) on the monotonic clock of the rig's log
            self.cause_ns = to_nanoseconds(msg.header.stamp) - (time.time_ns() - time.monotonic_ns())

    def _on_sample(self, msg: TipDeflection) -> None:
        self.samples += 1
        stamp_ns = to_nanoseconds(msg.header.stamp)
        if self._stale is not None and time.monotonic_ns() >= self._stale[1]:
            self._send(GOOD_VOLTAGE_V, self._stale[0])
            self.cause_ns, self._stale = time.monotonic_ns(), None
        if self.pending is not None:
            trip, self.pending = self.pending, None
            self._misbehave(trip, stamp_ns)
        elif self.heating:
            self._send(HEATING_VOLTAGE_V, stamp_ns)
        elif self.answering:
            self._send(GOOD_VOLTAGE_V if self.samples % 2 else -GOOD_VOLTAGE_V, stamp_ns)
            self.last_good_ns = time.monotonic_ns()
        self._last_stamp_ns = stamp_ns

    def _send(self, voltage: float, stamp_ns: int) -> None:
        command = VoltageCommand(voltage=voltage)
        command.header.stamp = from_nanoseconds(stamp_ns)
        self._commands.publish(command)

    def _misbehave(self, trip: str, stamp_ns: int) -> None:
        self.answering = False
        period_ns = round(self.period_s * 1e9)
        if trip == "NON_FINITE":
            self._send(math.nan, stamp_ns)
        elif trip == "MALFORMED":
            self._commands.publish(b"\x00\x01\x00\x00garbage, no VoltageCommand")
        elif trip == "OUT_OF_ORDER":
            self._send(GOOD_VOLTAGE_V, self._last_stamp_ns - period_ns)  # older than the last accepted
        elif trip == "FUTURE_STAMP":
            self._send(GOOD_VOLTAGE_V, stamp_ns + STAMP_OFFSET_PERIODS * period_ns)
        if trip == "WATCHDOG":  # nothing sent: the trip is due once its periods have passed
            self.cause_ns = self.last_good_ns + BENCH_WATCHDOG_PERIODS * period_ns
        elif trip == "STALE_STAMP":  # answered later, from _on_sample
            self._stale = (stamp_ns, time.monotonic_ns() + STALE_AFTER_PERIODS * period_ns)
        else:
            self.cause_ns = time.monotonic_ns()


def bench_shield(scenario: str) -> list[TripResult]:
    loaded = load_scenario(scenario).scenario
    with tempfile.TemporaryDirectory() as tmp, ros_process(interrupt=True):
        log, rig_port = Path(tmp) / "rig.csv", free_udp_port()
        processes = _rig_and_bridge(loaded, Path(tmp), log, rig_port)
        with _driving("shield_bench", processes, loaded.sample_time_s) as (node, executor, controller):
            spin_until(executor, lambda: controller.samples > 0, "bench-shield: no sample from the bridge")
            phases = [_phase(executor, controller, trip) for trip in TRIPS]
            phases += _below_the_controller(node, executor, controller, processes[1], rig_port, loaded.sample_time_s)
        results = _results(phases, log)
        if loaded.thermal.kind is ThermalKind.JOULE:
            results.append(_stuck_sensor(loaded, Path(tmp) / "stuck"))
        return results


def _rig_and_bridge(scenario: Scenario, folder: Path, log: Path, rig_port: int, rig_args: tuple[str, ...] = (),
                    bridge_args: tuple[str, ...] = ()) -> tuple[subprocess.Popen[bytes], subprocess.Popen[bytes]]:
    """The virtual rig (logging to `log`) and a bridge pointed at it, over UDP on loopback."""
    folder.mkdir(exist_ok=True)
    bridge_port = free_udp_port()
    calibration = str(with_new_key(virtual_rig_calibration(), folder))
    rig = subprocess.Popen([executable("sma_hardware_bridge", "virtual_rig"), "--scenario", scenario.name,
                            "--calibration", calibration, "--log", str(log),
                            "--listen", f"127.0.0.1:{rig_port}", "--bridge", f"127.0.0.1:{bridge_port}", *rig_args],
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=os.environ.copy())
    parameters = [f"calibration_file:={calibration}", f"sample_time_s:={scenario.sample_time_s!r}",
                  f"watchdog_periods:={BENCH_WATCHDOG_PERIODS}", "udp_local_host:=127.0.0.1",
                  f"udp_local_port:={bridge_port}", f"udp_rig_port:={rig_port}", *bridge_args]
    bridge = subprocess.Popen([executable("sma_hardware_bridge", "hardware_bridge_node"), "--ros-args",
                               *[a for p in parameters for a in ("-p", p)]],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=os.environ.copy())
    return rig, bridge


@contextlib.contextmanager
def _driving(name: str, processes: tuple[subprocess.Popen[bytes], ...], period_s: float
             ) -> Iterator[tuple[Node, EventsExecutor, Controller]]:
    """The stand-in controller on a node of its own, the bridge brought up; on leaving, the
    processes stopped and the node destroyed, however the bench ended."""
    node = Node(name)
    executor = EventsExecutor()
    executor.add_node(node)
    try:
        controller = Controller(node, period_s)
        activate(node, executor, "hardware_bridge")
        yield node, executor, controller
    finally:
        _stop(processes)
        executor.shutdown()
        node.destroy_node()


def _stop(processes: tuple[subprocess.Popen[bytes], ...]) -> None:
    for process in processes:
        if process.poll() is None:
            process.send_signal(signal.SIGINT)
            process.wait(timeout=30)


def _phase(executor: EventsExecutor, controller: Controller, trip: str) -> tuple[str, int, tuple[str, ...]]:
    """Good answers, then `trip`'s misbehaviour (or heating into the latch): (trip, cause, counted)."""
    controller.answering = True
    spin_for(executor, GOOD_S)
    before = controller.trips
    if trip == "OVER_TEMPERATURE":
        controller.cause_ns, controller.heating = None, True
        latched = before[Trip.OVER_TEMPERATURE] + 1
        spin_until(executor, lambda: controller.trips[Trip.OVER_TEMPERATURE] >= latched,
                   f"bench-shield: no over-temperature trip at {HEATING_VOLTAGE_V} V", HEATING_TIMEOUT_S)
        controller.heating = False
    else:
        controller.pending = trip
        spin_until(executor, lambda: controller.pending is None, "bench-shield: no sample to misbehave on")
    spin_for(executor, QUIET_S)  # (a stale answer goes out meanwhile)
    assert controller.cause_ns is not None
    return trip, controller.cause_ns, _counted(before, controller.trips)


def _stuck_sensor(scenario: Scenario, folder: Path) -> TripResult:
    """A rig whose temperature channel reads STUCK_AT_C whatever the wire does, a bridge given the
    wire's model, and the stand-in heating: from the start of the heating to 0 V at the device."""
    log, rig_port = folder / "rig.csv", free_udp_port()
    wire = (f"wire_model_file:={model_path(scenario.model)}", f"wire_ambient_c:={scenario.ambient_temperature_c!r}",
            f"wire_start_c:={scenario.initial_temperature_c!r}")
    processes = _rig_and_bridge(scenario, folder, log, rig_port, ("--temperature-fault", f"stuck:{STUCK_AT_C:g}"), wire)
    with _driving("shield_bench_stuck_sensor", processes, scenario.sample_time_s) as (_node, executor, controller):
        controller.answering = True
        spin_for(executor, GOOD_S)
        before = controller.trips
        controller.heating, controller.cause_ns = True, time.monotonic_ns()
        spin_until(executor, lambda: any(controller.trips[t] > before[t] for t in WIRE_MODEL_TRIPS),
                   f"bench-shield: the wire model did not trip at {HEATING_VOLTAGE_V} V on a stuck sensor",
                   HEATING_TIMEOUT_S)
        controller.heating = False
        spin_for(executor, QUIET_S)
        counted = _counted(before, controller.trips)
    (result,) = _results([("STUCK_SENSOR", controller.cause_ns, counted)], log)
    return dataclasses.replace(result, note=f"channel stuck at {STUCK_AT_C:g} degC; the wire model")


def _results(phases: list[tuple[str, int, tuple[str, ...]]], log: Path) -> list[TripResult]:
    """Each phase's figures from the rig's log: the first 0 V after its cause, the wire's peak until
    the next phase's cause."""
    zeros = _zero_arrivals(log.with_suffix(".commands.csv"))
    periods = _periods(log)
    results = []
    for k, (trip, cause_ns, counted) in enumerate(phases):
        end_ns = phases[k + 1][1] if k + 1 < len(phases) else math.inf
        peak = max((c for t, c, _w in periods if cause_ns <= t < end_ns), default=math.nan)
        if trip == "HOST_DEATH":
            held = [t for t, _c, watchdog in periods if watchdog and t >= cause_ns]
            results.append(TripResult(trip, counted, (held[0] - cause_ns) * 1e-9 if held else math.inf, peak,
                                      "the rig's own watchdog"))
        elif trip == "FORGED_FRAME":
            applied = _forged_applied(log.with_suffix(".commands.csv"))
            results.append(TripResult(trip, counted, math.nan, peak,
                                      "applied!" if applied else "dropped by the rig, never applied"))
        else:
            results.append(TripResult(trip, counted, _first_after(zeros, cause_ns), peak))
    return results


def _counted(before: list[int], after: list[int]) -> tuple[str, ...]:
    return tuple(Trip(reason).name for reason, (old, new) in enumerate(zip(before, after, strict=True)) if new > old)


def _below_the_controller(node: Node, executor: EventsExecutor, controller: Controller, bridge: subprocess.Popen[bytes],
                          rig_port: int, period_s: float) -> list[tuple[str, int, tuple[str, ...]]]:
    """A second command source, a forged frame to the rig, the host's death: (trip, cause, counted) each."""
    phases = []
    controller.answering = True
    spin_for(executor, GOOD_S)
    before = controller.trips
    rogue = node.create_publisher(VoltageCommand, topics.VOLTAGE_COMMAND, topics.STREAM_QOS)
    cause_ns = time.monotonic_ns()
    timer = node.create_timer(period_s, lambda: rogue.publish(VoltageCommand(voltage=ROGUE_VOLTAGE_V)))
    spin_until(executor, lambda: controller.trips[Trip.SEVERAL_SOURCES] > before[Trip.SEVERAL_SOURCES],
               "bench-shield: the second command source was not seen")
    spin_for(executor, QUIET_S)
    node.destroy_timer(timer)
    node.destroy_publisher(rogue)
    phases.append(("SEVERAL_SOURCES", cause_ns, _counted(before, controller.trips)))

    spin_for(executor, GOOD_S)  # the controller alone again
    before = controller.trips
    cause_ns = time.monotonic_ns()
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as stranger:
        forged = CommandFrame(FORGED_SEQUENCE, 0, FORGED_OUTPUT_V).encode(1, bytes(32))
        for _ in range(10):
            stranger.sendto(forged, ("127.0.0.1", rig_port))
    spin_for(executor, GOOD_S)
    phases.append(("FORGED_FRAME", cause_ns, _counted(before, controller.trips)))

    before = controller.trips
    cause_ns = time.monotonic_ns()
    bridge.send_signal(signal.SIGKILL)
    bridge.wait(timeout=30)
    spin_for(executor, DEATH_S)
    phases.append(("HOST_DEATH", cause_ns, _counted(before, controller.trips)))
    return phases


def _periods(path: Path) -> list[tuple[int, float, bool]]:
    """Per period of the rig's log: (when it was sent [monotonic ns], the wire [degC], watchdog held)."""
    with path.open() as stream:
        return [(int(row["host_ns"]), float(row["temperature_c"]), row["watchdog"] == "1")
                for row in csv.DictReader(stream)]


def _forged_applied(path: Path) -> bool:
    with path.open() as stream:
        return any(int(row["command_sequence"]) == FORGED_SEQUENCE for row in csv.DictReader(stream))


def _zero_arrivals(path: Path) -> list[int]:
    """When each 0 V command came to the rig [monotonic ns]."""
    with path.open() as stream:
        return [int(row["arrived_ns"]) for row in csv.DictReader(stream) if float(row["output_v"]) == 0.0]


def _first_after(arrivals: list[int], cause_ns: int) -> float:
    later = [t for t in arrivals if t >= cause_ns]
    return (later[0] - cause_ns) * 1e-9 if later else math.inf


def as_table(results: list[TripResult], period_s: float) -> str:
    header = (f"{'trip caused':22} {'trips counted':34} | {'cause -> 0 V at the device':>26} {'periods':>8} "
              f"{'wire peak':>10}")
    lines = [header, "-" * len(header)]
    for r in results:
        delay = (f"{r.note:>26} {'':>8}" if math.isnan(r.delay_s)
                 else f"{r.delay_s * 1e3:>23.2f} ms {r.delay_s / period_s:>8.2f}")
        lines.append(f"{r.trip:22} {' '.join(r.counted) or '-':34} | {delay} {r.peak_c:>7.1f} °C"
                     + (f"  ({r.note})" if r.note and not math.isnan(r.delay_s) else ""))
    lines.append(f"Ts = {period_s * 1e3:g} ms. cause: the bad command published (WATCHDOG: its "
                 f"{BENCH_WATCHDOG_PERIODS} periods without a valid command over); 0 V: the first 0 V command to "
                 "reach the virtual rig after it")
    return "\n".join(lines)

"""`virtual_rig`: a scenario's plant behind the bridge's protocol, as a real-time target would be:
over UDP (`--listen`, `--bridge`), or over a serial line (`--serial`: a pseudo-terminal, whose
device name is written to `--port-file` for the bridge's serial_port).

Every plant step (the scenario's plant.step_s, finer than or equal to its period), on its own
clock, the plant advances one step under the amplifier voltage held. Between steps the rig waits
on its link and takes each command as it comes (malformed or not newer ones counted and dropped;
the last good one is held, as a DAC holds its output), so its arrival time is measured, not
rounded up to the next step; every sample period the plant's sensors are read first and sent as raw DAQ volts
(the calibration inverted, then quantised like a 16-bit ADC over ±10 V). It is the rig end of
protocol 2 exactly as a rig builder's must be (`session.RigSession`): it sends nothing until the
bridge opened a session, applies only authentic new commands from the bridge's address and port,
clamps them to the calibration's output_range_v, and falls to 0 V by itself (flagging its samples)
when no valid command came for its watchdog's timeout (device_watchdog_ms, or 3 periods).
`--log` writes, per period, the sample sent and the voltage applied (CSV: the fields of `Period`),
and every command applied (CSV beside it, `.commands.csv`:
command_sequence, answers, output_v, arrived_ns on the host's monotonic clock, and latency_s from
the sample it answers for the first command answering that sample, else empty). `--stats` writes the run's timing at the
device as `plant_sim_node`'s stats_file does (JSON): sample-to-command latency, late commands,
samples no command answered, and the jitter of the rig's own sample period; and the rig's own
share: its work per plant step, and how long a command waited between the kernel's stamp of its
arrival (the time the latency counts, over UDP) and the rig's taking it.
The plant's power sensor (eq. 5's P for the linear plant, u^2/R for the physical one) goes on the
power channel when the calibration has one. `--temperature-fault` makes the temperature channel
lie (stuck, offset or late) as a faulty sensor would, to test what guards the wire without it.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import json
import math
import os
import select
import signal
import socket
import struct
import sys
import time
import tty
from collections import deque
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sma_beam_model.catalog import load_scenario
from sma_beam_model.errors import ConfigError
from sma_beam_model.plant import make_plant
from sma_common.timing import Timing

from .calibration import Calibration, Linear, load_calibration
from .protocol import COMMAND_BYTES, HELLO_BYTES, SampleFrame, SerialDecoder, encode_serial
from .session import RigSession

ADC_RANGE_V = 10.0
ADC_STEP_V = 2 * ADC_RANGE_V / 2**16
NANOSECONDS = 1_000_000_000
START_POLL_S = 0.01
MAX_LAG_STEPS = 10  # a loop further behind than this skips ahead instead of bursting steps
SO_TIMESTAMPNS = 35  # Linux's <asm-generic/socket.h> (Python's socket module does not name it)
TIMESPEC = struct.Struct("qq")  # the stamp it gives: struct timespec, 64-bit
TIMESTAMP_SPACE = socket.CMSG_SPACE(TIMESPEC.size)


def _raw(channel: Linear, value: float) -> float:
    """What the DAQ reads for a calibrated `value`: the calibration inverted, clipped and quantised."""
    volts = min(max((value - channel.offset) / channel.gain, -ADC_RANGE_V), ADC_RANGE_V)
    return round(volts / ADC_STEP_V) * ADC_STEP_V


@dataclass(frozen=True)
class Period:
    """One row of the rig's log: the sample it sent and what it applied."""

    sequence: int
    device_time_ns: int  # on the rig's clock, from its start
    host_ns: int  # when the sample was sent, on the host's monotonic clock
    deflection_m: float
    temperature_c: float  # the plant's (hotter) wire as its sensor reads it
    applied_v: float  # the amplifier output held
    command_sequence: int  # of the command held
    command_answers: int  # the sample the held command answers
    watchdog: bool  # the rig's watchdog held 0 V


@dataclass
class TemperatureFault:
    """What a faulty temperature channel reads instead of the wire: `stuck` at `value` degC, the
    wire `offset` by `value` K, or the wire `lag` `value` seconds late."""

    kind: str
    value: float
    _history: deque[tuple[float, float]] = dataclasses.field(default_factory=deque)

    KINDS = ("stuck", "offset", "lag")

    @classmethod
    def parse(cls, text: str) -> TemperatureFault:
        kind, _, value = text.partition(":")
        try:
            number = float(value)
        except ValueError:
            number = math.nan
        if kind not in cls.KINDS or not math.isfinite(number) or (kind == "lag" and number <= 0):
            raise ConfigError("--temperature-fault", f"{text!r}: give stuck:DEGC, offset:K or lag:SECONDS")
        return cls(kind, number)

    def reading(self, wire_c: float, time_s: float) -> float:
        if self.kind == "stuck":
            return self.value
        if self.kind == "offset":
            return wire_c + self.value
        self._history.append((time_s, wire_c))
        while len(self._history) > 1 and self._history[1][0] <= time_s - self.value:
            self._history.popleft()
        return self._history[0][1]


def _csv(value: object) -> str:
    if isinstance(value, bool):
        return str(int(value))
    return repr(float(value)) if isinstance(value, float) else str(value)


class UdpLink:
    """Datagrams from any other address or port than the bridge's are dropped and counted. Each
    comes with the time the kernel took it in (SO_TIMESTAMPNS, on Linux): a command's arrival as a
    rig's network interface would stamp it, whatever this process was doing then."""

    def __init__(self, listen: tuple[str, int], bridge: tuple[str, int]) -> None:
        self._bridge = (socket.gethostbyname(bridge[0]), bridge[1])
        self._socket = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._socket.bind(listen)
        self._socket.setblocking(False)
        try:
            self._socket.setsockopt(socket.SOL_SOCKET, SO_TIMESTAMPNS, 1)
            self.kernel_stamps = True
        except OSError:  # not Linux: stamped as read
            self.kernel_stamps = False
        self.name = str(self._socket.getsockname()[1])
        self.errors: dict[str, int] = {}

    def send(self, frame: bytes) -> None:
        self._socket.sendto(frame, self._bridge)

    def fileno(self) -> int:
        return self._socket.fileno()

    def receive(self) -> list[tuple[bytes, float]]:
        """Every datagram that came (without waiting), with when it came [s, monotonic]."""
        datagrams: list[tuple[bytes, float]] = []
        while True:
            try:
                data, ancillary, _flags, sender = self._socket.recvmsg(4096, TIMESTAMP_SPACE)
            except BlockingIOError:
                return datagrams
            if sender[:2] == self._bridge:
                datagrams.append((data, _arrival_s(ancillary)))
            else:
                self.errors["address"] = self.errors.get("address", 0) + 1


def _arrival_s(ancillary: list[tuple[int, int, bytes]]) -> float:
    """The kernel's receive stamp (CLOCK_REALTIME) on the monotonic clock; now if there is none."""
    for level, kind, data in ancillary:
        if level == socket.SOL_SOCKET and kind == SO_TIMESTAMPNS and len(data) >= TIMESPEC.size:
            seconds, nanoseconds = TIMESPEC.unpack_from(data)
            kernel_ns = int(seconds) * NANOSECONDS + int(nanoseconds)
            return time.monotonic() - (time.time_ns() - kernel_ns) * 1e-9
    return time.monotonic()


class PtyLink:
    """The rig's end of a pseudo-terminal; the bridge opens the other end (`name`) as its serial port."""

    def __init__(self) -> None:
        self._master, follower = os.openpty()
        tty.setraw(follower)
        os.set_blocking(self._master, False)
        self.name = os.ttyname(follower)
        self._follower = follower  # kept open: the pty lives while either end is open
        self._decoder = SerialDecoder((COMMAND_BYTES, HELLO_BYTES))

    @property
    def errors(self) -> dict[str, int]:
        return self._decoder.errors

    def fileno(self) -> int:
        return self._master

    def send(self, frame: bytes) -> None:
        with contextlib.suppress(BlockingIOError):  # nobody reads the line: lost, as on a real wire
            os.write(self._master, encode_serial(frame))

    def receive(self) -> list[tuple[bytes, float]]:
        """Every frame whole on the line, with when it was read (a pty has no kernel stamp)."""
        data = b""
        while True:
            try:
                chunk = os.read(self._master, 4096)
            except (BlockingIOError, OSError):
                break
            if not chunk:
                break
            data += chunk
        arrived = time.monotonic()
        return [(frame, arrived) for frame in self._decoder.feed(data)] if data else []


class VirtualRig:
    def __init__(self, scenario: str, plant_kind: str | None, calibration: Calibration,
                 link: UdpLink | PtyLink, temperature_fault: TemperatureFault | None = None) -> None:
        loaded = load_scenario(scenario, {"plant.kind": plant_kind} if plant_kind else None)
        self.period_s = loaded.scenario.sample_time_s
        self._plant = make_plant(loaded.scenario, loaded.models)
        self._steps_per_period = round(self.period_s / self._plant.step_s)
        self._steps = 0
        self._calibration = calibration
        self._link = link
        self._temperature_fault = temperature_fault
        if calibration.key is None:
            raise ConfigError("key_file", "required: the rig authenticates its link (sma rig-key FILE makes a key)")
        self.session = RigSession(calibration.key, calibration.watchdog_s(self.period_s), calibration.output_range_v)
        self.output_v = 0.0  # the DAQ output held
        self.sequence = 0
        self.command_sequence: int | None = None
        self.watchdog_trips = 0  # times the rig's watchdog took the output to 0 V
        self._watchdog_held = True
        self.periods: list[Period] = []
        self.applied: list[tuple[int, int, float, int, float | None]] = []  # sequence, answers, V, ns, latency
        self._sent_at: dict[int, float] = {}
        self._sample_times_s: list[float] = []
        self._own_delays_s: list[float] = []  # from a command's arrival at the link to the rig's taking it
        self._step_costs_s: list[float] = []  # the rig's own work per plant step

    @property
    def bad_commands(self) -> dict[str, int]:
        return self.session.dropped

    def _take_commands(self) -> None:
        for data, arrived in self._link.receive():
            taken = time.monotonic()
            ack, command = self.session.take(data, arrived)
            if ack is not None:
                self._link.send(ack)
            if command is None:
                continue
            self._own_delays_s.append(taken - arrived)
            self.command_sequence, self.output_v = command.sequence, self.session.output_v(arrived)
            sent = self._sent_at.pop(command.answers, None)  # the first command answering it: its latency
            self.applied.append((command.sequence, command.answers, self.output_v, round(arrived * NANOSECONDS),
                                 None if sent is None else arrived - sent))

    def _watchdog(self, now_s: float) -> None:
        """The output the rig holds now: 0 V once no valid command came for the watchdog's timeout."""
        self.output_v = self.session.output_v(now_s)
        held = not self.session.live(now_s)
        self.watchdog_trips += held and not self._watchdog_held and self.session.session != 0
        self._watchdog_held = held

    def step(self, device_time_ns: int) -> None:
        """One plant step: the commands that came applied at once, a sample sent at each period."""
        started = time.perf_counter()
        self._take_commands()
        self._watchdog(time.monotonic())
        c = self._calibration
        if self._steps % self._steps_per_period == 0:
            out = self._plant.measure()
            channel_c = (out.temperature_c if self._temperature_fault is None
                         else self._temperature_fault.reading(out.temperature_c, device_time_ns * 1e-9))
            temperature = None if c.temperature is None else _raw(c.temperature, channel_c)
            power = None if c.power is None else _raw(c.power, out.power_w)
            frame = SampleFrame(self.sequence, device_time_ns, _raw(c.laser, out.deflection_m),
                                _raw(c.voltage_monitor, out.voltage_v), _raw(c.current_monitor, out.current_a),
                                temperature, power)
            sealed = self.session.seal_sample(frame, time.monotonic())
            if sealed is not None:  # no session, no samples: nobody may read the rig unauthenticated
                self._link.send(sealed)
            self._sent_at[self.sequence] = sent = time.monotonic()
            self._sample_times_s.append(sent)
            self._sent_at.pop(self.sequence - 1000, None)
            self.periods.append(Period(self.sequence, device_time_ns, round(sent * NANOSECONDS), out.deflection_m,
                                       out.temperature_c, c.amplifier_gain * self.output_v,
                                       self.command_sequence or 0, self.session.answers, self._watchdog_held))
            self.sequence += 1
        self._plant.advance(c.amplifier_gain * self.output_v, self._plant.step_s)
        self._steps += 1
        self._step_costs_s.append(time.perf_counter() - started)

    def run(self, seconds: float, stop: list[bool], done_file: Path | None = None) -> None:
        """For `seconds` (0: until `stop`); with a `done_file`, that is written after `seconds` and
        the rig runs on until `stop` (so that whoever stops it stops the bridge first)."""
        start = time.monotonic()
        deadline = start
        step_s = self._plant.step_s
        done = False
        while not stop[0]:
            if seconds > 0 and not done and deadline - start >= seconds:
                if done_file is None:
                    break
                done_file.touch()
                done = True
            now = time.monotonic()
            while now < deadline:  # commands as they come, until the step is due
                if select.select([self._link], [], [], deadline - now)[0]:
                    self._take_commands()
                now = time.monotonic()
            if now - deadline > MAX_LAG_STEPS * step_s:
                deadline = now
            self.step(round((deadline - start) * NANOSECONDS))
            deadline += step_s

    def stats(self) -> dict[str, object]:
        latencies = [latency for *_command, latency in self.applied if latency is not None]
        periods = np.diff(self._sample_times_s)
        return {"ticks_done": self.sequence, "mode": "realtime", "device": "virtual rig",
                "command_latency_us": {**Timing.of_seconds(latencies).as_dict(), "count": len(latencies)},
                "late_commands": sum(latency > self.period_s for latency in latencies),
                "unanswered_samples": self.sequence - len(latencies),
                "bad_commands": self.bad_commands,
                "clamped_commands": self.session.clamped,
                "device_watchdog_trips": self.watchdog_trips,
                "link_errors": getattr(self._link, "errors", {}),
                "arrival_stamps": "kernel" if getattr(self._link, "kernel_stamps", False) else "read",
                "rig_own_delay_us": Timing.of_seconds(self._own_delays_s).as_dict(),
                "step_cost_us": Timing.of_seconds(self._step_costs_s).as_dict(),
                "plant_period_us": Timing.of_seconds(periods).as_dict(),
                "plant_period_jitter_us": Timing.of_seconds(np.abs(periods - self.period_s)).as_dict()}

    def write_log(self, path: Path) -> None:
        lines = [",".join(field.name for field in dataclasses.fields(Period))]
        lines += [",".join(_csv(value) for value in dataclasses.astuple(period)) for period in self.periods]
        path.write_text("\n".join(lines) + "\n")
        lines = ["command_sequence,answers,output_v,arrived_ns,latency_s"]
        lines += [f"{c},{a},{float(v)!r},{t},{'' if dt is None else repr(float(dt))}"
                  for c, a, v, t, dt in self.applied]
        path.with_suffix(".commands.csv").write_text("\n".join(lines) + "\n")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="virtual_rig", description=__doc__.split("\n\n")[0])
    parser.add_argument("--scenario", default="paper-experiment")
    parser.add_argument("--plant-kind", choices=["linear", "physical"], default=None)
    parser.add_argument("--calibration", required=True, help="the rig's calibration YAML (as the bridge's)")
    parser.add_argument("--listen", default="127.0.0.1:5006", help="HOST:PORT for commands")
    parser.add_argument("--bridge", default="127.0.0.1:5005", help="HOST:PORT the samples go to")
    parser.add_argument("--seconds", type=float, default=0.0, help="run this long (0: until SIGINT/SIGTERM)")
    parser.add_argument("--start-file", type=Path, default=None,
                        help="the plant's clock starts once this file exists (the link is open before)")
    parser.add_argument("--log", type=Path, default=None, help="CSV of every period (and of every command)")
    parser.add_argument("--done-file", type=Path, default=None,
                        help="written once --seconds have passed; the rig then runs on until SIGINT/SIGTERM")
    parser.add_argument("--stats", type=Path, default=None, help="the run's timing at the device (JSON)")
    parser.add_argument("--serial", action="store_true", help="a serial line (a pseudo-terminal) instead of UDP")
    parser.add_argument("--port-file", type=Path, default=None,
                        help="write the UDP port it listens on, or the serial device name, here")
    parser.add_argument("--temperature-fault", metavar="KIND:VALUE", default=None,
                        help="the temperature channel lies: stuck:DEGC, offset:K or lag:SECONDS")
    options = parser.parse_args(argv)
    try:
        fault = None if options.temperature_fault is None else TemperatureFault.parse(options.temperature_fault)
        link = PtyLink() if options.serial else UdpLink(_address(options.listen), _address(options.bridge))
        rig = VirtualRig(options.scenario, options.plant_kind, load_calibration(options.calibration), link, fault)
    except (ConfigError, OSError) as error:
        sys.exit(f"virtual_rig: {error}")
    stop = [False]

    def request_stop(_signum: int, _frame: object) -> None:
        stop[0] = True

    signal.signal(signal.SIGINT, request_stop)
    signal.signal(signal.SIGTERM, request_stop)
    if options.port_file is not None:
        options.port_file.write_text(link.name)
    while options.start_file is not None and not options.start_file.exists() and not stop[0]:
        time.sleep(START_POLL_S)
    rig.run(options.seconds, stop, options.done_file)
    if options.log is not None:
        rig.write_log(options.log)
    if options.stats is not None:
        options.stats.write_text(json.dumps(rig.stats(), indent=2))


def _address(text: str) -> tuple[str, int]:
    host, _, port = text.rpartition(":")
    return host, int(port)


if __name__ == "__main__":
    main()

"""`plant_sim_node`: the simulated beam on the graph. Thin: `Simulation` does the physics.

Publishes tip_deflection, wire_temperature and wire_power each controller period (deflection last
in lockstep, first in real time: `SensorPublishers`) and applies voltage_command, read from its
bytes as the bridge reads it (a malformed one is 0 V in real time, ignored in lockstep). Two modes:
- lockstep (default): publishes /clock; after a sample it waits for the command answering that
  sample (same stamp), then advances one period. Deterministic, and as fast as the graph runs.
  The other nodes run on sim time (use_sim_time). In open loop there is no answer to wait
  for: a wall timer paces the samples (open_loop_period_s).
- real time: a wall timer at the plant's step applies the latest command, and 0 V once no
  command has come for COMMAND_TIMEOUT_PERIODS periods (a dead controller means 0 V here too);
  samples every period.
The run starts on the ~/start service (std_srvs/Trigger), or with autostart as soon as every
measurement topic has `expected_subscribers` subscribers (a sample nobody hears would stall a
lockstep run), and the node exits when the scenario's duration is done. With open_loop the
commands are ignored (u = 0, or the chirp of an identification scenario).

A controller in the same process (`sim_mpc`) may take the samples and hand back its commands by
direct calls (`attach`, `take_commands_directly`), as rclcpp's intra-process communication
would; the topics are still published for every other subscriber. It counts as a subscriber. In
lockstep its answers are applied in turn, not nested, the executor running between batches.

The simulated amplifier reports on shield_status as the bridge's shield does: when it trips (its
wire model latches, a second command source appears or leaves) and once more when the run is
done, so that a bag holds every trip of the plant side and the samples it published.
"""

from __future__ import annotations

import json
import math
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from rclpy.duration import Duration
from rclpy.executors import Executor
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from std_srvs.srv import Trigger

from sma_beam_model.catalog import load_scenario
from sma_beam_model.errors import ConfigError
from sma_beam_model.plant import PlantOutput
from sma_beam_model.settings import options_from_parameters, parameter_specs_of
from sma_beam_model.wire_guard import GuardTrip
from sma_common import topics
from sma_common.cdr import MessageWriter, StampedValue, stamped_value
from sma_common.log_throttle import LogThrottle
from sma_common.node_main import run_node
from sma_common.parameters import NodeConfigError, accept_number_texts, declare
from sma_common.published_counts import PublishedCounts
from sma_common.sensors import SampleSink, SensorPublishers
from sma_common.sources import Sources
from sma_common.stamps import NANOSECONDS_PER_SECOND, from_nanoseconds
from sma_common.timing import Timing
from sma_interfaces.msg import ShieldStatus, VoltageCommand

from .options import SimulatorOptions
from .simulation import COMMAND_TIMEOUT_PERIODS, CommandHold, Sample, Simulation

# shield_status's trip numbers and names, and the amplifier's trips among them.
TRIP_NAMES = {getattr(ShieldStatus, name): name.removeprefix("TRIP_") for name in dir(ShieldStatus)
              if name.startswith("TRIP_")}
GUARD_TRIPS = {GuardTrip.MODEL_OVER_TEMPERATURE: ShieldStatus.TRIP_MODEL_OVER_TEMPERATURE,
               GuardTrip.SENSOR_DISAGREES: ShieldStatus.TRIP_SENSOR_DISAGREES}

AUTOSTART_CHECK_S = 0.01  # how often autostart looks for its subscribers (wall time)
FINAL_SAMPLES_ACK_TIMEOUT = Duration(seconds=10.0)
# Lockstep with a controller in the process: ticks run one after the other for this many before
# the executor has its turn (services, signals, timers), about 30 ms (docs/performance.md, "The loop").
LOCKSTEP_TICKS_PER_TURN = 100


class PlantSimNode(Node):
    def __init__(self, name: str = "plant_sim", **kwargs: Any) -> None:
        """`name` and rclpy's Node keywords (namespace, parameter_overrides, context, cli_args):
        a host process composes the node as it wants it; a configuration it refuses is a
        NodeConfigError, never an exit."""
        super().__init__(name, **kwargs)
        accept_number_texts(self)  # ros2 param load of its own dump (rclpy#1672)

        try:
            values = declare(self, parameter_specs_of(SimulatorOptions()))
            options = options_from_parameters(SimulatorOptions, values)
            loaded = load_scenario(options.scenario, {"plant.kind": options.plant_kind} if options.plant_kind
                                   else None, options.model_file or None)
        except ConfigError as error:
            raise NodeConfigError(self.get_name(), error) from None
        self.lockstep = options.lockstep
        self._stats_file = options.stats_file
        self._published_counts_file = options.published_counts_file
        self._expected_subscribers = options.expected_subscribers
        self._open_loop_period_s = options.open_loop_period_s
        open_loop, autostart = options.open_loop, options.autostart
        self.sim = Simulation(loaded.scenario, loaded.models, open_loop)
        qos = topics.STREAM_QOS
        self._published = PublishedCounts()
        create_publisher = self._published.counting(self.create_publisher)
        self._clock_publisher = create_publisher(Clock, topics.CLOCK, qos) if self.lockstep else None
        self._sensors = SensorPublishers(create_publisher, ticking_first=not self.lockstep)
        self._write_clock = MessageWriter(Clock)
        self._status = create_publisher(ShieldStatus, topics.SHIELD_STATUS, qos)
        self._last_trip = ShieldStatus.TRIP_NONE
        self._sources = Sources(self, self._on_command_sources)
        # As bytes, as the bridge reads them: the stamp and voltage straight from the message (cdr.py).
        self._command_subscription = self.create_subscription(VoltageCommand, topics.VOLTAGE_COMMAND,
                                                              self._on_command_bytes, topics.SUBSCRIBER_QOS,
                                                              event_callbacks=self._sources.event_callbacks(),
                                                              raw=True)
        self._log = LogThrottle()  # a flood of bad commands gets one error a second
        self._sample_sinks: list[SampleSink] = []
        self._applying = False  # lockstep: a command from a controller in this process is being applied
        self.create_service(Trigger, "~/start", self._on_start)
        self.create_service(Trigger, "~/progress", self._on_progress)
        self._started = False
        self._finished = False
        self._hold = CommandHold(COMMAND_TIMEOUT_PERIODS * self.sim.scenario.sample_time_s)
        self._latencies_s: list[float] = []
        self._step_times_s: list[float] = []  # real time: when each plant step ran (wall clock)
        self._late_commands = 0
        self._autostart_timer = self.create_timer(AUTOSTART_CHECK_S, self._autostart) if autostart else None

    @property
    def finished(self) -> bool:
        return self._finished

    def stop_safely(self) -> None:
        """Before the process goes: every sample delivered to every subscriber (a process that
        exits at once takes its unsent tail with it, and the recorder never sees it), then the stats."""
        publishers = [*self._sensors.publishers.values(), self._status]
        publishers += [self._clock_publisher] if self._clock_publisher is not None else []
        for publisher in publishers:
            if not publisher.wait_for_all_acked(FINAL_SAMPLES_ACK_TIMEOUT):
                self.get_logger().warning(f"{publisher.topic_name}: not every subscriber acknowledged the last "
                                          f"samples within {FINAL_SAMPLES_ACK_TIMEOUT.nanoseconds * 1e-9:.0f} s")
        self._published.write(self._published_counts_file)
        self._write_stats()

    # -- a controller in this process ----------------------------------------------------------------
    guards_the_wire = False  # a simulated wire: the MPC's own silence ticks and watchdog give its 0 V

    def attach(self, take_sample: SampleSink) -> None:
        """Hand every sample to `take_sample` too, once published."""
        self._sample_sinks.append(take_sample)

    def detach(self, take_sample: SampleSink) -> None:
        self._sample_sinks.remove(take_sample)

    def take_commands_directly(self) -> Callable[[StampedValue], None]:
        """No voltage_command subscription any more: the function the controller hands its commands
        to, to be called on the thread that spins the executor (or any other, see below)."""
        self.destroy_subscription(self._command_subscription)
        executor, spinning = self.executor, threading.get_ident()
        assert executor is not None, "add the node to its executor first"
        waiting: list[StampedValue] = []  # lockstep: commands answered inside the one being applied

        def take_command(command: StampedValue) -> None:
            if threading.get_ident() != spinning:
                # From the MPC's watchdog thread: the node's state is the executor thread's to change.
                executor.create_task(self._on_command, command)
            elif not self.lockstep:
                self._on_command(command)  # held for the next plant step, as one from the graph
            elif self._applying:
                # Applying a command publishes the next sample, whose tick answers at once: that
                # answer waits here until the current one returns, rather than nesting in it.
                waiting.append(command)
            else:
                self._apply_in_turn(command, waiting, executor)

        return take_command

    def _apply_in_turn(self, command: StampedValue, waiting: list[StampedValue], executor: Executor) -> None:
        """Lockstep commands from a controller in this process, each answer applied after the
        last, LOCKSTEP_TICKS_PER_TURN at a time; then the next goes through the executor."""
        self._applying = True
        try:
            for _ in range(LOCKSTEP_TICKS_PER_TURN):
                self._on_command(command)
                if not waiting:
                    return
                command = waiting.pop(0)
            for deferred in (command, *waiting):
                executor.create_task(self._on_command, deferred)
            waiting.clear()
        finally:
            self._applying = False

    # -- running -------------------------------------------------------------------------------------
    def _matched_subscribers(self) -> int:
        return self._sensors.subscription_count() + len(self._sample_sinks)

    def _autostart(self) -> None:
        if self._matched_subscribers() >= self._expected_subscribers and self._autostart_timer is not None:
            self.destroy_timer(self._autostart_timer)
            self._autostart_timer = None
            self._start()

    def _on_start(self, _request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        matched = self._matched_subscribers()
        if self._started:  # asking twice is harmless (a lost answer is asked for again)
            response.success, response.message = True, "already running"
        elif matched < self._expected_subscribers:
            response.success = False
            response.message = f"waiting for subscribers ({matched} of {self._expected_subscribers})"
        else:
            response.success, response.message = True, "started"
            self._start()
        return response

    def _on_progress(self, _request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        """Ticks done, as "DONE/TOTAL" (for `sma run`'s progress line)."""
        response.success, response.message = self._started, f"{self.sim.tick}/{self.sim.ticks}"
        return response

    def _start(self) -> None:
        self._started = True
        mode = "lockstep" if self.lockstep else "real time"
        loop = "open loop" if self.sim.open_loop else "closed loop"
        self.get_logger().info(f"{self.sim.scenario.name}: {self.sim.ticks} ticks, {mode}, {loop}")
        if not self.lockstep:
            self.create_timer(self.sim.plant_step_s, self._on_plant_step)
            self._publish(self.sim.sample())
        elif self.sim.open_loop:
            self.create_timer(self._open_loop_period_s, self._on_open_loop_tick)
        else:
            self._publish(self.sim.sample())

    def _on_command_sources(self, several: bool) -> None:
        """A second voltage_command publisher: 0 V (held in real time, applied in lockstep) until one is left."""
        names = ", ".join(self._sources.names(topics.VOLTAGE_COMMAND))
        if several:
            self._last_trip = ShieldStatus.TRIP_SEVERAL_SOURCES
        self._send_status()
        if several:
            self._hold.command(0.0, time.monotonic())
            self.get_logger().error(f"SEVERAL_SOURCES: several publishers of {topics.VOLTAGE_COMMAND} ({names}): "
                                    "none is obeyed, 0 V until one is left")
        else:
            self.get_logger().info(f"one publisher of {topics.VOLTAGE_COMMAND} again ({names})")

    def _on_command_bytes(self, data: bytes) -> None:
        command = stamped_value(data)
        if command is not None:
            self._on_command(command)
            return
        # Not a well-formed VoltageCommand: no voltage can be read from it, nor the sample it answers.
        if self._log.allows("malformed command"):
            self.get_logger().error(f"a {topics.VOLTAGE_COMMAND} message that is not a well-formed VoltageCommand "
                                    f"({len(data)} bytes): " + ("ignored" if self.lockstep else "applying 0 V"))
        if self._started and not self._finished and not self.lockstep:
            self._hold.command(0.0, time.monotonic())

    def _on_command(self, command: StampedValue) -> None:
        if not self._started or self._finished or self.sim.open_loop:
            return
        sec, nanosec, commanded = command
        voltage = commanded if math.isfinite(commanded) and not self._sources.several else 0.0
        if not math.isfinite(commanded) and self._log.allows("non-finite command"):
            self.get_logger().error(f"non-finite command {commanded}: applying 0 V")
        stamp_ns = sec * NANOSECONDS_PER_SECOND + nanosec
        if not self.lockstep:
            self._hold.command(voltage, time.monotonic())
            latency = (self.get_clock().now().nanoseconds - stamp_ns) * 1e-9
            self._latencies_s.append(latency)
            self._late_commands += latency > self.sim.scenario.sample_time_s
            return
        if stamp_ns != self.sim.stamp_ns:
            return  # not the answer to the current sample (e.g. the MPC's 0 V on deactivate)
        self.sim.apply(voltage)
        self._report_guard()
        self._next_or_finish()

    def _on_open_loop_tick(self) -> None:
        if self._finished:
            return
        self._publish(self.sim.sample())
        self.sim.apply(self.sim.open_loop_voltage())
        self._report_guard()
        if self.sim.done:
            self._finish()

    def _on_plant_step(self) -> None:
        if self._finished:
            return
        now = time.monotonic()
        self._step_times_s.append(now)
        voltage = self.sim.open_loop_voltage() if self.sim.open_loop else self._hold.voltage(now)
        advanced = self.sim.advance_step(voltage)
        self._report_guard()
        if advanced:
            self._next_or_finish()

    def _report_guard(self) -> None:
        """The amplifier's thermal limit latched since the last look: said once per latch."""
        trip, self.sim.guard_trip = self.sim.guard_trip, None
        guard = self.sim.guard
        if trip is not None and guard is not None:
            self._last_trip = GUARD_TRIPS[trip]
            self._send_status()
            self.get_logger().error(f"{trip.value}: the amplifier's wire model reached {guard.modelled_c:.1f} degC "
                                    f"(cutoff {guard.limits.cutoff_c:g}): 0 V until it has cooled below the "
                                    "re-enable level")

    def _next_or_finish(self) -> None:
        if self.sim.done:
            self._finish()
        else:
            self._publish(self.sim.sample())

    def _finish(self) -> None:
        self._finished = True
        self._send_status()
        self.get_logger().info(f"run complete: {self.sim.ticks} ticks")

    # -- messages ------------------------------------------------------------------------------------
    def _publish(self, sample: Sample) -> None:
        if self.lockstep:
            stamp_ns = sample.stamp_ns
            assert self._clock_publisher is not None
            self._clock_publisher.publish(self._write_clock(clock=divmod(stamp_ns, NANOSECONDS_PER_SECOND)))
        else:
            stamp_ns = self.get_clock().now().nanoseconds
            self._hand_over(stamp_ns, sample.output)  # real time: the controller first, its latency is the loop's
        self._sensors.publish(divmod(stamp_ns, NANOSECONDS_PER_SECOND), sample.output)
        if self.lockstep:  # once /clock and the sample are out, as through the graph
            self._hand_over(stamp_ns, sample.output)

    def _send_status(self) -> None:
        """The amplifier's shield_status: its trips so far, what it gives, the samples published."""
        trips = [0] * (max(TRIP_NAMES) + 1)
        trips[ShieldStatus.TRIP_SEVERAL_SOURCES] = self._sources.several_times
        guard = self.sim.guard
        for trip, count in ({} if guard is None else guard.trips).items():
            trips[GUARD_TRIPS[trip]] = count
        msg = ShieldStatus(last_trip=self._last_trip, last_trip_name=TRIP_NAMES[self._last_trip], trips=trips,
                           clamped_commands=self.sim.clipped_commands, active=self._started and not self._finished,
                           over_temperature_latched=guard is not None and guard.latched is not None,
                           wire_guard=guard is not None, modelled_temperature=math.nan if guard is None
                           else guard.modelled_c, output_voltage=self.sim.applied_v, samples=self.sim.tick,
                           command_sources=self._sources.names(topics.VOLTAGE_COMMAND) if self._sources.several
                           else [])
        msg.header.stamp = from_nanoseconds(self.sim.stamp_ns if self.lockstep else self.get_clock().now().nanoseconds)
        self._status.publish(msg)

    def _hand_over(self, stamp_ns: int, output: PlantOutput) -> None:
        for take_sample in self._sample_sinks:
            take_sample(stamp_ns, output)

    def _write_stats(self) -> None:
        if not self._stats_file:
            return
        stats: dict[str, Any] = {"ticks_done": self.sim.tick, "ticks": self.sim.ticks,
                                 "mode": "lockstep" if self.lockstep else "realtime"}
        if self._latencies_s:
            latency = Timing.of_seconds(self._latencies_s).as_dict()
            stats["command_latency_us"] = {**latency, "count": len(self._latencies_s)}
            stats["late_commands"] = self._late_commands
            stats["command_timeouts"] = self._hold.timeouts
        stats["clipped_commands"] = self.sim.clipped_commands
        stats["several_sources_trips"] = self._sources.several_times
        if self.sim.guard is not None:
            stats["wire_guard"] = {"trips": {trip.value: count for trip, count in self.sim.guard.trips.items()},
                                   "peak_modelled_c": self.sim.guard.peak_c}
        if len(self._step_times_s) > 1:
            periods = np.diff(self._step_times_s)
            stats["plant_period_us"] = Timing.of_seconds(periods).as_dict()
            stats["plant_period_jitter_us"] = Timing.of_seconds(np.abs(periods - self.sim.plant_step_s)).as_dict()
        Path(self._stats_file).write_text(json.dumps(stats, indent=2))


def main(args: list[str] | None = None) -> None:
    run_node(PlantSimNode, args)

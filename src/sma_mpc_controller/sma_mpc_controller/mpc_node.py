"""`mpc_node`: the MPC as a lifecycle node. Thin: messages in, `MpcController.step()`, messages out.

configure builds the QP; only an active node publishes commands; deactivate and shutdown publish
0 V; a transition that is not possible from the current state is refused with a reason, and a
finalized node ends its process. One tick per new tip_deflection sample (`SampleGate`), as soon
as the wire temperature and power of the same sample are in too (when thermal limits need
them), so that a lockstep run is deterministic. A timer ticks when the data has fallen
silent for the safety layer's stale age (stale_after_ticks) after the first sample since
activation, so that the safety layer gives 0 V for stale data and forgets the estimates; a sample
that is merely late is waited for, never answered early by a tick on old data (a tick 1.5
periods on was 0.35-0.7 % of a 1 kHz run's ticks in two processes, most of them fallbacks).

In real time a watchdog thread (`watchdog.py`) publishes 0 V whenever no command has gone out
for WATCHDOG_PERIODS periods once samples are coming: a flooded or stalled executor never leaves
a voltage standing. Beside the bridge in one process neither the timer nor the watchdog runs: the
bridge's shield gives 0 V for silence and missing commands itself, and the tick runs on its
I/O thread, which should have the interpreter to itself.

Beside a simulator or the hardware bridge in the same process (`sim_mpc`, `bridge_mpc`), the node
may take its samples from it and hand it its commands by direct calls instead of through
subscriptions (`take_samples_from`, `hand_commands_to`), as rclcpp's intra-process communication
would; every command is still published for every other subscriber. The bridge hands samples over
on a thread of its own, so one lock guards the node's state: a tick, a silence tick, a parameter
change and a lifecycle transition each run whole, and the 0 V of a deactivation is the last word.

A parameter change is checked as a whole and the complete new controller (design, QP, solver) is
built in the check: it is swapped in only when built, and a failure refuses the change. The hard
ceilings (hard_*) are fixed at start: live limits can only be tighter.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Callable
from functools import partial
from typing import Any, Protocol

from rcl_interfaces.msg import SetParametersResult
from rclpy.duration import Duration
from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn
from rclpy.parameter import Parameter
from rclpy.time import Time as ClockTime

from sma_beam_model.catalog import load_scenario
from sma_beam_model.errors import ConfigError
from sma_beam_model.settings import ParameterSpec, ParameterValue
from sma_common import published_counts, topics
from sma_common.cdr import MessageWriter, StampedValue
from sma_common.lifecycle import refuse_impossible_transitions
from sma_common.log_throttle import LogThrottle
from sma_common.message_types import message_class
from sma_common.node_main import run_node
from sma_common.parameters import NodeConfigError, accept_number_texts, declare
from sma_common.sensor_subscription import ReadingCallback, SensorSubscription
from sma_common.sensors import SENSORS, TICKING_SENSOR, Readout, SampleSink
from sma_common.stamps import NANOSECONDS_PER_SECOND
from sma_interfaces.msg import ControllerSettings, MpcDiagnostics, VoltageCommand

from .adaptation import AdaptationEstimate
from .config import MpcConfig
from .controller import MpcController, Prediction, Slacks, TickResult
from .measurements import Reading
from .parameters import (
    MODEL_FILE_DESCRIPTION,
    NODE_SPECS,
    SCENARIO_DESCRIPTION,
    config_from_parameters,
    parameter_specs,
    settings_json,
)
from .safety import SafetyCounters
from .sampling import SampleGate
from .watchdog import CommandWatchdog

DEFAULT_SCENARIO = "paper-simulation"
FINAL_ACK_TIMEOUT = Duration(seconds=3.0)
WATCHDOG_PERIODS = 3  # real time: 0 V when no command went out for this many periods
NO_PREDICTION = ((), (), ())  # the diagnostics' predicted outputs of a tick without a plan
# The adaptation's fields of a tick without its estimate (adaptation off, or no plan): two wires' NaN.
NO_ADAPTATION: dict[str, Any] = dict(
    wire_heating_factor=[math.nan] * 2, wire_heating_factor_std=[math.nan] * 2, wire_cooling_factor=[math.nan] * 2,
    wire_cooling_factor_std=[math.nan] * 2, ambient_offset=math.nan, ambient_offset_std=math.nan,
    limit_margin=[math.nan] * 2)
SAMPLE_VALUES = tuple((sensor.name, sensor.value_attribute) for sensor in SENSORS)  # (sensor, readout attribute)


class SampleSource(Protocol):
    """A simulator or bridge in this process that hands each sample to a function (see `take_sample`)."""

    # Whether it gives the wire 0 V by itself when commands stop or samples fall silent (the bridge's
    # shield): then this node needs neither its silence timer nor its watchdog thread, and the
    # hot thread the samples come on has the interpreter to itself.
    guards_the_wire: bool

    def attach(self, take_sample: SampleSink) -> None: ...

    def detach(self, take_sample: SampleSink) -> None: ...


class MpcNode(LifecycleNode):
    def __init__(self, name: str = "mpc_node", **kwargs: Any) -> None:
        """`name` and rclpy's Node keywords (namespace, parameter_overrides, context, cli_args):
        a host process composes the node as it wants it; a configuration it refuses is a
        NodeConfigError, never an exit."""
        super().__init__(name, **kwargs)
        accept_number_texts(self)  # ros2 param load of its own dump (rclpy#1672)
        self._published = published_counts.PublishedCounts()
        try:
            # The scenario gives every other parameter its default, so it is declared first.
            scenario = self._declare_text("scenario", DEFAULT_SCENARIO, SCENARIO_DESCRIPTION)
            model_file = self._declare_text("model_file", "", MODEL_FILE_DESCRIPTION)
            self._published_counts_file = str(declare(self, list(NODE_SPECS))[published_counts.PARAMETER])
            loaded = load_scenario(scenario, model=model_file or None)
            self._specs = {spec.name: spec for spec in parameter_specs(loaded, scenario, model_file)}
            declare(self, [spec for spec in self._specs.values() if spec.name not in ("scenario", "model_file")])
            self.config = config_from_parameters(self._values())
        except ConfigError as error:  # a bad scenario or parameter: the host process decides
            raise NodeConfigError(self.get_name(), error) from None
        self._ceilings = self.config.ceilings  # fixed for the node's life
        self._pending: tuple[MpcConfig, MpcController | None] | None = None
        self.add_on_set_parameters_callback(self._check_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)
        self.controller: MpcController | None = None
        self._active = False
        self._gate = self._new_gate()
        self._deflection_stamp: tuple[int, int] | None = None  # (sec, nanosec) of the newest sample
        self._measuring = False  # a deflection arrived since activation
        self._last_tick_s = 0.0
        self._finalized = False
        # The executor, the watchdog thread and a sample source's own thread (the bridge's) all tick
        # or publish. Re-entrant: in lockstep a simulator in this process applies a command at once,
        # and the next sample's tick runs inside that.
        self._lock = threading.RLock()
        self._sample_source: SampleSource | None = None
        self._lockstep = False  # on sim time (set on configure)
        self._command_sinks: list[Callable[[StampedValue], None]] = []
        self._write_command, self._write_diagnostics = MessageWriter(VoltageCommand), MessageWriter(MpcDiagnostics)
        self._log = LogThrottle()  # the watchdog's warning may come every few periods
        self._watchdog = CommandWatchdog(WATCHDOG_PERIODS * self.config.scenario.sample_time_s, self._on_watchdog)
        refuse_impossible_transitions(self)
        self._settings_pub = self._published.counting(self.create_publisher)(ControllerSettings, topics.MPC_SETTINGS,
                                                                              topics.SETTINGS_QOS)
        self._publish_settings()

    def _declare_text(self, name: str, default: str, description: str) -> str:
        return str(declare(self, [ParameterSpec(name, default, description, read_only=True)])[name])

    def _values(self) -> dict[str, ParameterValue]:
        return {name: self.get_parameter(name).value for name in self._specs}

    def _new_gate(self) -> SampleGate:
        limits = self.config.safety_limits()
        self._silent_after_s = limits.stale_after_s  # the silence timer's tick gives 0 V for stale data
        return SampleGate(self.config.scenario.sample_time_s, limits.future_tolerance_s,
                          limits.thermal_measurements_required)

    # -- parameters: validated as a whole; an invalid change is refused and nothing changes --------
    def _check_parameters(self, changes: list[Parameter]) -> SetParametersResult:
        values = self._values()
        values.update({change.name: change.value for change in changes})
        self._pending = None
        try:
            config = config_from_parameters(values, self._ceilings)
            candidate = None if self.controller is None else self.controller.reconfigured(config)
        except ConfigError as error:  # DesignError and SolverUnavailableError too
            return SetParametersResult(successful=False, reason=str(error))
        self._pending = config, candidate
        return SetParametersResult(successful=True)

    def _apply_parameters(self, _changes: list[Parameter]) -> None:
        if self._pending is None:
            return
        with self._lock:  # between two ticks: the new controller carries on from the last one
            (self.config, candidate), self._pending = self._pending, None
            if candidate is not None and self.controller is not None:
                candidate.continue_from(self.controller)
                self.controller = candidate
                self.get_logger().info("parameters changed: QP rebuilt")
            limits = self.config.safety_limits()
            self._gate.retune(limits.future_tolerance_s, limits.thermal_measurements_required)
            self._silent_after_s = limits.stale_after_s
        self._publish_settings()

    def _publish_settings(self) -> None:
        """The whole configuration now in force, for the recorder (and so for replay)."""
        assert self.config.ceilings is not None
        msg = ControllerSettings(parameters_json=settings_json(self._values(), self.config.ceilings))
        msg.header.stamp = self.get_clock().now().to_msg()
        self._settings_pub.publish(msg)

    # -- lifecycle -----------------------------------------------------------------------------------
    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        try:
            self.controller = MpcController(self.config)
        except ConfigError as error:  # DesignError and SolverUnavailableError too
            self.get_logger().error(f"configure failed: {error}")
            return TransitionCallbackReturn.FAILURE
        create_publisher = self._published.counting(self.create_lifecycle_publisher)
        self._command_pub = create_publisher(VoltageCommand, topics.VOLTAGE_COMMAND, topics.STREAM_QOS)
        self._diagnostics_pub = create_publisher(MpcDiagnostics, topics.MPC_DIAGNOSTICS, topics.STREAM_QOS)
        self._lockstep = lockstep = bool(self.get_parameter("use_sim_time").value)  # every sample must arrive
        if self._sample_source is not None:
            self._sample_source.attach(self.take_sample)
            self._measurement_subscriptions = {}
        else:
            self._measurement_subscriptions = {
                sensor.name: SensorSubscription(self, message_class(sensor.type_name), sensor.topic,
                                                self._on_arrival(sensor.name), lockstep,
                                                partial(self._on_sensor_sources, sensor.name, sensor.topic))
                for sensor in SENSORS}
        # Every half stale age: the tick it looks for is due only then, and a timer at the loop's rate
        # would wake the executor between every two samples for nothing.
        self._silence_timer = (None if self._source_guards_the_wire()
                               else self.create_timer(self._silent_after_s / 2, self._on_silence))
        self.get_logger().info(f"configured: {self.config.scenario.name}, solver {self.config.solver}, "
                               f"np {self.config.scenario.controller.horizon}")
        return TransitionCallbackReturn.SUCCESS

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        assert self.controller is not None
        result = super().on_activate(state)  # the publishers first: a lockstep tick below publishes
        with self._lock:
            self.controller.reset()
            self._last_tick_s = self._now_s()
            self._active = True
            if self._lockstep:
                # Sim time stood still while inactive: the sample the simulator waits on is due now
                # (left unanswered, the loop would wait for good).
                self._tick_if_due(self._last_tick_s)
            else:
                self._gate.reset()  # in real time a sample from before activation is stale: no tick
        if not self.get_parameter("use_sim_time").value and not self._source_guards_the_wire():
            self._watchdog.start()
        return result

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        with self._lock:  # no tick after this 0 V
            self._active = self._measuring = False
            self._publish_zero()
        self._watchdog.stop()
        return super().on_deactivate(state)

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        with self._lock:
            self._destroy_entities()
        return TransitionCallbackReturn.SUCCESS

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        self.stop_safely()
        self._finalized = True
        return TransitionCallbackReturn.SUCCESS

    @property
    def finished(self) -> bool:
        """Finalized: nothing more it can do, so its process ends."""
        return self._finalized

    def stop_safely(self) -> None:
        """0 V on the wire before the node goes (also from the SIGINT/SIGTERM path), and a wait until
        every subscriber has it and the last diagnostics: a process that exits at once can take an
        unsent sample with it (with asynchronous publication, several). Then the counts of what it
        published."""
        if self._active:
            with self._lock:  # no tick after this 0 V
                self._active = self._measuring = False
                self._publish_zero()
            self._watchdog.stop()
            for publisher in (self._command_pub, self._diagnostics_pub):
                publisher.wait_for_all_acked(FINAL_ACK_TIMEOUT)
        self._published.write(self._published_counts_file)

    def destroy_node(self) -> None:
        self._watchdog.stop()  # its thread must not outlive the publisher it uses
        super().destroy_node()

    def _destroy_entities(self) -> None:
        if self.controller is None:
            return
        for subscription in self._measurement_subscriptions.values():
            subscription.destroy()
        if self._sample_source is not None:
            self._sample_source.detach(self.take_sample)
        if self._silence_timer is not None:
            self.destroy_timer(self._silence_timer)
        self.destroy_lifecycle_publisher(self._command_pub.publisher)
        self.destroy_lifecycle_publisher(self._diagnostics_pub.publisher)
        self.controller = None

    # -- a simulator in this process -----------------------------------------------------------------
    def take_samples_from(self, source: SampleSource) -> None:
        """Samples from `source` by direct call instead of the three subscriptions (before configure).

        On sim time each sample then sets the node's clock (`take_sample`), so the node stops
        listening to /clock: in the composed lockstep loop its copy of every /clock message, taken
        inside the simulator's publish and handled by the executor later, cost a few per cent of
        the loop's rate (docs/performance.md, "The loop")."""
        self._sample_source = source
        self._time_source.detach_node()

    def _source_guards_the_wire(self) -> bool:
        return self._sample_source is not None and self._sample_source.guards_the_wire

    def hand_commands_to(self, take_command: Callable[[StampedValue], None]) -> None:
        """Every command published goes to `take_command` too, as (sec, nanosec, voltage): just after
        in lockstep, just before in real time."""
        self._command_sinks.append(take_command)

    def take_sample(self, stamp_ns: int, readout: Readout) -> None:
        """One sample from the simulator or the bridge (a rig may have no temperature channel: None),
        on any thread. In lockstep it was just published with its /clock: the node's clock is set
        to it first, as /clock would set it. Its readings come in the sensors' order, as published."""
        sec, nanosec = divmod(stamp_ns, NANOSECONDS_PER_SECOND)
        with self._lock:
            if self._lockstep:
                self.get_clock().set_ros_time_override(ClockTime(nanoseconds=stamp_ns,
                                                                 clock_type=self.get_clock().clock_type))
            now = self._now_s()  # one clock reading for the sample's readings and its tick
            for sensor, attribute in SAMPLE_VALUES:
                value = getattr(readout, attribute)
                if value is not None:
                    self._on_reading(sensor, sec, nanosec, value, now)

    # -- ticks (now_s: the clock's time when the reading came) -----------------------------------------
    def _on_sensor_sources(self, sensor: str, topic: str, several: bool) -> None:
        """A second publisher of a sensor topic came (0 V until one is left: rule 0), or left."""
        subscriptions = self._measurement_subscriptions
        with self._lock:
            if self.controller is not None:
                self.controller.safety.several_sources = any(s.sources.several for s in subscriptions.values())
        if several:
            publishers = ", ".join(subscriptions[sensor].sources.names(topic))
            self.get_logger().error(f"SEVERAL_SOURCES: several publishers of {topic} ({publishers}): "
                                    "0 V until one is left")
        else:
            self.get_logger().info(f"{topic}: one publisher again")

    def _on_arrival(self, sensor: str) -> ReadingCallback:
        """A subscription's callback: the reading, with the clock read as its message arrives."""
        return lambda sec, nanosec, value: self._on_reading(sensor, sec, nanosec, value, self._now_s())

    def _on_reading(self, sensor: str, sec: int, nanosec: int, value: float, now_s: float) -> None:
        if not self._gate.receive(sensor, Reading(value, sec + nanosec * 1e-9), now_s):
            return
        if sensor == TICKING_SENSOR:  # a command answers this reading's stamp
            self._deflection_stamp = sec, nanosec
            self._measuring = self._active
        self._tick_if_due(now_s)

    def _tick_if_due(self, now_s: float) -> None:
        if self._gate.tick_due():
            self._tick(now_s)

    def _on_silence(self) -> None:
        if not self._silent(self._now_s()):  # a look without the lock: the samples' callbacks need it
            return
        with self._lock:
            now = self._now_s()
            if self._silent(now):
                self._tick(now)

    def _silent(self, now_s: float) -> bool:
        return self._measuring and now_s - self._last_tick_s > self._silent_after_s

    def _tick(self, now: float) -> None:
        if not self._active or self.controller is None:
            return
        self._last_tick_s = now
        self._gate.mark_ticked()
        result = self.controller.step(now, self._gate.measurements)
        stamp = self._command_stamp()
        self._send(stamp, result.voltage)
        self._watchdog.feed()
        controller = self.controller
        fields = _diagnostics(result, controller.predict(result), controller.slacks(result), self.config.solver)
        counts = _counts(controller.safety.counters, self._gate.rejected_stamps, self._malformed(),
                         self._watchdog.trips)
        self._diagnostics_pub.publish(self._write_diagnostics(header=(stamp, ""), **fields, **counts))

    def _command_stamp(self) -> tuple[int, int]:
        """The stamp of the deflection sample a command answers (the clock's now before any)."""
        if self._deflection_stamp is None:
            now: tuple[int, int] = self.get_clock().now().seconds_nanoseconds()
            return now
        return self._deflection_stamp

    def _malformed(self) -> int:
        return sum(subscription.malformed for subscription in self._measurement_subscriptions.values())

    def _publish_zero(self) -> None:
        """0 V, in lockstep as the answer to the newest sample (the simulator applies it and goes
        on to the next, which waits for the next activation); in real time stamped now."""
        if self.controller is None:
            return
        self._send(self._command_stamp() if self._lockstep else self.get_clock().now().seconds_nanoseconds(), 0.0)

    def _send(self, stamp: tuple[int, int], voltage: float) -> None:
        with self._lock:
            if not self._lockstep:
                self._hand_on(stamp, voltage)  # real time: a simulator in this process holds it first
            # As bytes: building and converting the message cost more than the rest of publishing.
            self._command_pub.publish(self._write_command(header=(stamp, ""), voltage=voltage))
            if self._lockstep:
                self._hand_on(stamp, voltage)  # lockstep: out first, as through the graph; the next sample follows

    def _hand_on(self, stamp: tuple[int, int], voltage: float) -> None:
        command = (*stamp, voltage)
        for take_command in self._command_sinks:
            take_command(command)

    def _on_watchdog(self) -> bool:
        """From the watchdog thread: no command for WATCHDOG_PERIODS periods; whether it gave 0 V.
        Only once samples have come since activation: before, this controller has put no voltage
        on the wire, and 0 V published then would reach no one who needs it (a recorder not yet
        matched counts it as lost)."""
        if not (self._active and self._measuring):
            return False
        self._publish_zero()
        if self._log.allows("watchdog"):
            self.get_logger().warning(f"no command for {WATCHDOG_PERIODS} periods (executor flooded or "
                                      f"stalled): 0 V, {self._watchdog.trips + 1} times so far")
        return True

    def _now_s(self) -> float:
        return float(self.get_clock().now().nanoseconds) * 1e-9


def _counts(counters: SafetyCounters, stamps_refused_on_arrival: int, malformed: int,
            watchdog_trips: int) -> dict[str, Any]:
    """The MpcDiagnostics counters: each safety rule's ticks, and the inputs refused before them."""
    return dict(
        watchdog_trips=watchdog_trips, rejected_malformed=malformed,
        rejected_non_finite=counters.rejected_non_finite,
        rejected_bad_stamp=counters.rejected_bad_stamp + stamps_refused_on_arrival,
        rejected_implausible=counters.rejected_implausible, stale_data_ticks=counters.stale_data,
        over_temperature_ticks=counters.over_temperature, solver_failures=counters.solver_failures,
        invalid_solutions=counters.invalid_solutions, several_sources_ticks=counters.several_sources)


def _diagnostics(result: TickResult, prediction: Prediction | None, slacks: Slacks, solver: str) -> dict[str, Any]:
    """The MpcDiagnostics fields of a tick but its header and counters."""
    predicted: tuple[Any, Any, Any] = NO_PREDICTION if prediction is None else prediction
    return dict(
        status=int(result.status), status_name=result.status.name, solver_name=solver,
        iterations=int(result.iterations), solve_time=result.solve_time_s, tick_time=result.tick_time_s,
        objective=result.objective, slack_temperature=slacks.temperature_k,
        slack_power=slacks.power_w, planned_voltage=result.planned_voltage, voltage=result.voltage,
        safety_action=int(result.safety_action), fallback_active=result.fallback_active,
        floor_yielded=result.floor_yielded, deadline_misses=result.deadline_misses, predicted_deflection=predicted[0],
        predicted_temperature=predicted[1], predicted_power=predicted[2], **_adaptation(result.adaptation))


def _adaptation(estimate: AdaptationEstimate | None) -> dict[str, Any]:
    """The MpcDiagnostics fields of the online thermal adaptation (NaN without an estimate)."""
    if estimate is None:
        return NO_ADAPTATION
    return dict(wire_heating_factor=estimate.heating, wire_heating_factor_std=estimate.heating_std,
                wire_cooling_factor=estimate.cooling, wire_cooling_factor_std=estimate.cooling_std,
                ambient_offset=estimate.ambient_offset_k, ambient_offset_std=estimate.ambient_offset_std_k,
                limit_margin=estimate.margin_k)


def main(args: list[str] | None = None) -> None:
    run_node(MpcNode, args)

"""`hardware_bridge_node`: a real rig on the graph, with the simulator's topics. Thin: frames
(`protocol`), calibration, the shield and the device back end do the work.

Lifecycle: configure opens the device (and starts reading it), cleanup releases it; only an
active bridge publishes measurements and drives a non-zero voltage. The I/O thread opens an
authenticated session with the rig (`session.BridgeSession`: a Hello every HELLO_INTERVAL_S until
the rig's Ack, and while the device is silent that long, since a rig that restarted has none);
frames that are not authentic, of another session, or not newer are dropped and counted, never
published. While more than one node publishes voltage_command, none is obeyed (SEVERAL_SOURCES). The rig's samples pace
everything: an I/O thread takes each frame, publishes wire_temperature (when the rig has the
channel), wire_power and tip_deflection stamped with the device's sample time, and gives the
shield its chance to trip (watchdog, over temperature) on every sample. A voltage_command is
checked by the shield and written to the device at once. The device gets at least one command
per sample: when none was written since the previous sample, the shield's output is written
again, so a lost or corrupted command frame (a 0 V one above all) is repaired a period later.
0 V is written on deactivate, cleanup, shutdown, SIGINT/SIGTERM and any exception in the I/O
path. Every trip is published on shield_status (and once a second), so it is recorded.
The I/O thread never publishes itself: a publisher thread takes its messages from an outbox, so a
publish that blocks in the middleware (seen for seconds after a subscriber was killed -9) cannot
hold back the shield's writes to the device.

Beside the MPC in the same process (`bridge_mpc`), the I/O thread is the loop's one hot thread:
it reads the sample, lets the shield see it, runs the MPC's tick (`attach`) and writes the command
the MPC hands straight to the shield (`take_commands_directly`), waking no other thread on the
way; the sample and the status go to the publisher thread after the write. Frames that came
while a tick ran are all taken (the shield sees each, each is published) and the tick answers
the newest only, so a controller that falls behind once does not stay behind (a queue of samples
did, in a loaded 1 kHz run: every tick then answered a sample too old for the shield). The
shield checks a command handed over as one from the topic. A tick that overruns cannot hold the
wire's voltage: a guard thread, looking every half watchdog, trips the shield (WATCHDOG) and
writes 0 V once a tick has run longer than the shield's watchdog. Should the MPC's tick raise,
the wire gets 0 V (IO_ERROR) and the loop carries on with the next sample.
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
import queue
import secrets
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from functools import partial
from typing import Any

from rclpy.duration import Duration
from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn

from sma_beam_model.catalog import load_model
from sma_beam_model.errors import ConfigError
from sma_beam_model.joule import JouleWires
from sma_beam_model.settings import options_from_parameters, parameter_specs_of
from sma_beam_model.wire_guard import WireGuard, WireGuardLimits
from sma_common import topics
from sma_common.cdr import StampedValue, stamped_value
from sma_common.lifecycle import refuse_impossible_transitions
from sma_common.log_throttle import LogThrottle
from sma_common.node_main import run_node
from sma_common.parameters import NodeConfigError, accept_number_texts, declare
from sma_common.published_counts import PublishedCounts
from sma_common.sensors import SENSORS, SampleSink, SensorPublishers
from sma_common.sources import Sources
from sma_common.stamps import NANOSECONDS_PER_SECOND, from_nanoseconds
from sma_interfaces.msg import ShieldStatus, VoltageCommand

from .calibration import CalibratedSample, Calibration, load_calibration
from .device_clock import DeviceClock
from .devices.base import Device, DeviceError
from .options import BridgeOptions, make_device
from .protocol import FrameError, SampleFrame
from .session import KEY_BYTES_WRITTEN, BridgeSession
from .shield import Shield, ShieldLimits, Trip

STATUS_PERIOD_S = 1.0
POLL_S = 0.05  # the I/O thread's longest wait for a frame (so that it stops promptly)
FINAL_ACK_TIMEOUT_S = 3.0  # on stopping: for the last samples and status to be published and acknowledged
ANSWERABLE_SAMPLES = 256  # stamps of recent samples, to tell the rig which sample a command answers
OUTBOX_MESSAGES = 1000  # what the I/O thread may queue for publishing; when full, the oldest goes
HELLO_INTERVAL_S = 0.1  # how often the bridge asks a rig that has not answered for a session
FORGED = ("mac", "session", "watchdog")  # frame faults counted as forged_frames, not malformed ones


class HardwareBridgeNode(LifecycleNode):
    def __init__(self, device_factory: Callable[[BridgeOptions, Calibration], Device] = make_device,
                 name: str = "hardware_bridge", **kwargs: Any) -> None:
        """`device_factory` makes the device on configure (tests give a scripted one); `name` and
        rclpy's Node keywords as for MpcNode."""
        super().__init__(name, **kwargs)
        accept_number_texts(self)  # ros2 param load of its own dump (rclpy#1672)
        self._device_factory = device_factory
        try:
            values = declare(self, parameter_specs_of(BridgeOptions()) + parameter_specs_of(ShieldLimits()))
            self.options = options_from_parameters(BridgeOptions, values)
            self.limits = options_from_parameters(ShieldLimits, values)
            if not self.options.calibration_file:
                raise ConfigError("calibration_file", "required: the rig's calibration YAML")
            self.calibration: Calibration = load_calibration(self.options.calibration_file)
            self.options.check_against(self.calibration)
            self._guard = self._wire_guard()
            if self.calibration.key is None:  # a DAQ card in this process: no link to authenticate
                self.calibration = dataclasses.replace(self.calibration,
                                                       key=secrets.token_bytes(KEY_BYTES_WRITTEN))
        except ConfigError as error:
            raise NodeConfigError(self.get_name(), error) from None
        self._lock = threading.Lock()  # the I/O thread and the executor both use shield and device
        self.shield = self._new_shield()
        self.device: Device | None = None
        self._session = self._new_session()
        self._active = False
        self._io_thread: threading.Thread | None = None
        self._publisher_thread: threading.Thread | None = None
        self._guard_thread: threading.Thread | None = None  # with a controller in this process
        self._tick_started_s: float | None = None  # monotonic, while the I/O thread runs a tick
        self._taking = threading.Lock()  # held by the I/O thread from a frame's arrival to its publishing's queueing
        self._outbox: queue.Queue[Callable[[], None]] = queue.Queue(maxsize=OUTBOX_MESSAGES)
        self._stop_io = threading.Event()
        self._device_clock = DeviceClock()
        self._sim_time = True  # until configure looks
        self._status: Any = None  # the shield_status publisher, once configured
        self._sensors: SensorPublishers | None = None  # the sensors' publishers, once configured
        self._published = PublishedCounts()
        self._finalized = False
        self._commands: Any = None  # the voltage_command subscription, unless a controller hands them over
        self._commands_direct = False
        self._sources: Sources | None = None  # who publishes voltage_command (not with a direct controller)
        self._sample_sinks: list[SampleSink] = []  # replaced whole: the I/O thread reads it
        self._log = LogThrottle()  # for the warnings that may come with every sample
        self._reset_counts()
        refuse_impossible_transitions(self)

    def _new_shield(self) -> Shield:
        """A shield with no command or trip from before; the wire model goes on, as the wire's heat does."""
        return Shield(self.limits, self.options.sample_time_s, self._guard)

    def _wire_guard(self) -> WireGuard | None:
        """The wire model the options name, starting at wire_start_c (a temperature reading above it
        lifts it at once; a sensor reading low cannot lower it), for as long as this node lives."""
        if not self.options.wire_model_file:
            return None
        wires = JouleWires.from_eq5(load_model(self.options.wire_model_file).thermal, self.options.sample_time_s)
        limits = WireGuardLimits(cutoff_c=self.limits.cutoff_c, reenable_c=self.limits.reenable_c)
        return WireGuard(wires, self.options.wire_ambient_c, self.options.wire_start_c, limits)

    def _new_session(self) -> BridgeSession:
        assert self.calibration.key is not None
        return BridgeSession(self.calibration.key, self.calibration.watchdog_s(self.options.sample_time_s))

    def _reset_counts(self) -> None:
        self.samples = self.malformed_frames = self.sequence_errors = self.stale_samples = self.device_silences = 0
        self.forged_frames = 0  # frames whose MAC failed, of another session, or an Ack to no Hello
        self.device_watchdog = True  # the rig's latest sample said its watchdog holds 0 V
        self.device_watchdog_trips = 0
        self._hello_sent_s = -HELLO_INTERVAL_S
        self.unpublished = 0  # messages the outbox dropped (the graph took longer than OUTBOX_MESSAGES)
        self.device_silent = False
        self._last_sequence: int | None = None
        self._waiting_reported = False
        self._sample_sequences: dict[int, int] = {}  # stamp [ns] -> the sample's sequence
        self._commands_sent = 0
        self._answers = 0  # the sequence of the sample the latest command answers
        self._last_written_v: float | None = None
        self._written_since_sample = False
        self._last_status_s = 0.0

    # -- lifecycle -----------------------------------------------------------------------------------
    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        options = self.options
        self.device = self._device_factory(options, self.calibration)
        try:
            self.device.open()
        except DeviceError as error:
            self.get_logger().error(f"configure failed: {error}")
            self.device = None
            return TransitionCallbackReturn.FAILURE
        qos = topics.STREAM_QOS
        has_temperature = self.calibration.temperature is not None
        self._sensors = SensorPublishers(self._published.counting(self.create_lifecycle_publisher),
                                         tuple(s for s in SENSORS if not s.optional or has_temperature),
                                         ticking_first=True)
        self._status = self._published.counting(self.create_publisher)(ShieldStatus, topics.SHIELD_STATUS, qos)
        if not self._commands_direct:
            self._sources = Sources(self, self._on_command_sources)
            self._commands = self.create_subscription(VoltageCommand, topics.VOLTAGE_COMMAND, self._on_command,
                                                      topics.SUBSCRIBER_QOS, raw=True,
                                                      event_callbacks=self._sources.event_callbacks())
        self.shield = self._new_shield()
        self._sim_time = self.get_clock().ros_time_is_active
        self._device_clock.reset()
        self._reset_counts()
        self._session = self._new_session()  # a new session: no frame of an earlier one counts
        self._say_hello()
        self._stop_io.clear()
        self._io_thread = threading.Thread(target=self._io_loop, name="bridge-io", daemon=True)
        self._publisher_thread = threading.Thread(target=self._publish_loop, name="bridge-publish", daemon=True)
        self._io_thread.start()
        self._publisher_thread.start()
        if self._commands_direct:
            self._guard_thread = threading.Thread(target=self._guard_loop, name="bridge-guard", daemon=True)
            self._guard_thread.start()
        link = (options.serial_port if options.device == "serial"
                else f"{options.udp_rig_host}:{options.udp_rig_port}")
        self.get_logger().info(f"configured: {options.device} rig {link}, "
                               f"Ts {options.sample_time_s * 1e3:g} ms, temperature channel "
                               f"{'yes' if has_temperature else 'no (not published)'}")
        return TransitionCallbackReturn.SUCCESS

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        with self._lock:
            self.shield = self._new_shield()  # nothing from before drives
            self._active = True
        return super().on_activate(state)

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._to_zero(Trip.STOPPED)
        return super().on_deactivate(state)

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._release()
        self._destroy_entities()
        return TransitionCallbackReturn.SUCCESS

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        self.stop_safely()
        self._finalized = True
        return TransitionCallbackReturn.SUCCESS

    @property
    def finished(self) -> bool:
        """Finalized (the shutdown transition): nothing more it can do, so its process ends."""
        return self._finalized

    def stop_safely(self) -> None:
        """0 V at the device before the node goes (also from SIGINT/SIGTERM); then every sample it
        took from the rig is published and, with the final status (whose `samples` counts them),
        acknowledged by every subscriber, within FINAL_ACK_TIMEOUT: a recorder that lags loses no
        tail. Then the device is released."""
        with self._lock:
            self._active = False  # no sample taken from now on is published
            self._write_best_effort_zero()  # a rig already gone cannot take it (its own watchdog gives 0 V)
        deadline = time.monotonic() + FINAL_ACK_TIMEOUT_S
        if self._taking.acquire(timeout=FINAL_ACK_TIMEOUT_S):  # what the I/O thread took is in the outbox
            self._taking.release()
        while not self._outbox.empty() and self._publisher_thread is not None and time.monotonic() < deadline:
            time.sleep(POLL_S / 10)  # the publisher thread empties it
        self._release()  # trips STOPPED, stops the threads
        self._publish_status()  # the final status, after any the publisher thread still had
        publishers = [*(self._sensors.publishers.values() if self._sensors is not None else []), self._status]
        for publisher in publishers:
            if publisher is not None and not publisher.wait_for_all_acked(
                    Duration(seconds=max(deadline - time.monotonic(), 0.1))):
                self.get_logger().warning(f"{publisher.topic_name}: not every subscriber acknowledged the last "
                                          f"messages within {FINAL_ACK_TIMEOUT_S:g} s")
        self._published.write(self.options.published_counts_file)

    def destroy_node(self) -> None:
        self._release()  # the I/O thread must not outlive the publishers it uses
        super().destroy_node()

    def _release(self) -> None:
        """0 V, the threads stopped, the device closed; once released (no device), nothing to do and
        nothing more published: the final status stays the last."""
        if self.device is None:
            return
        self._to_zero(Trip.STOPPED)
        self._stop_io.set()
        for thread in (self._io_thread, self._publisher_thread, self._guard_thread):
            if thread is not None:
                thread.join(timeout=5.0)
        self._io_thread = self._publisher_thread = self._guard_thread = None
        with contextlib.suppress(queue.Empty):
            while True:
                self._outbox.get_nowait()  # nothing from before is published after a restart
        with self._lock:
            if self.device is not None:
                self.device.close()
                self.device = None

    def _destroy_entities(self) -> None:
        if self._commands is not None:
            self.destroy_subscription(self._commands)
            self._commands = None
        if self._sensors is not None:
            for publisher in self._sensors.publishers.values():
                self.destroy_lifecycle_publisher(publisher.publisher)
            self._sensors = None
        self.destroy_publisher(self._status.publisher)
        self._status = None

    def _to_zero(self, reason: Trip) -> None:
        with self._lock:
            self._active = False
            self.shield.trip(reason)
            self._write_best_effort_zero()
        self._publish_status()

    # -- a controller in this process ----------------------------------------------------------------
    guards_the_wire = True  # the shield's watchdog and the device-silence guard give 0 V by themselves

    def attach(self, take_sample: SampleSink) -> None:
        """Hand the newest sample to `take_sample` on the I/O thread, before it is published: the
        command it hands back is written before anything else happens."""
        self._sample_sinks = [*self._sample_sinks, take_sample]

    def detach(self, take_sample: SampleSink) -> None:
        self._sample_sinks = [sink for sink in self._sample_sinks if sink is not take_sample]

    def take_commands_directly(self) -> Callable[[StampedValue], None]:
        """No voltage_command subscription, and the guard of overrunning ticks (from configure on):
        the function the controller hands its commands to, from any thread."""
        self._commands_direct = True
        return self._apply_command

    # -- commands (executor thread, or the thread a controller in this process ticks on) -------------
    def _on_command_sources(self, several: bool) -> None:
        assert self._sources is not None
        with self._lock:
            self.shield.command_sources(several)
            if several:
                self._write(0.0)
        names = ", ".join(self._sources.names(topics.VOLTAGE_COMMAND))
        if several:
            self.get_logger().error(f"several publishers of {topics.VOLTAGE_COMMAND} ({names}): none is obeyed, "
                                    "0 V until one is left")
        else:
            self.get_logger().info(f"one publisher of {topics.VOLTAGE_COMMAND} again ({names}): its next valid "
                                   "command drives")
        self._publish_status()

    def _on_command(self, data: bytes) -> None:
        self._apply_command(stamped_value(data))

    def _apply_command(self, command: StampedValue | None) -> None:
        """A command (sec, nanosec, voltage), or None for one that could not be read."""
        with self._lock:
            if not self._active:
                return
            now_s = self._now_ns() * 1e-9
            if command is None:
                trip = self.shield.malformed()
            else:
                sec, nanosec, voltage = command
                trip = self.shield.command(voltage, sec + nanosec * 1e-9, now_s)
                self._answers = self._sample_sequences.get(sec * NANOSECONDS_PER_SECOND + nanosec, self._answers)
            self._write(self.shield.output(now_s))
        if trip is not Trip.NONE:
            self._publish_status()

    # -- samples (I/O thread) ------------------------------------------------------------------------
    def _io_loop(self) -> None:
        timeout_s = self.options.device_timeout_periods * self.options.sample_time_s
        last_sample_s = time.monotonic()
        while not self._stop_io.is_set():
            failed = True
            with self._zero_volts_on_any_error("I/O error"):
                if self._needs_session(last_sample_s):
                    self._say_hello()
                if self._take_samples():
                    last_sample_s = time.monotonic()
                failed = False
            if time.monotonic() - last_sample_s > timeout_s:  # a device failing every read is silent too
                with self._zero_volts_on_any_error("I/O error"):
                    self._on_silence()
            if failed:
                self._stop_io.wait(POLL_S)  # no busy loop on a broken device

    @contextlib.contextmanager
    def _zero_volts_on_any_error(self, what: str) -> Iterator[None]:
        """The bridge's one catch-all: whatever fails in its threads (the device, its driver, a
        controller in this process), the wire gets 0 V first, and the error is reported after."""
        try:
            yield
        # Any exception at all, deliberately: whatever it is, 0 V must follow.
        except Exception as error:  # noqa: BLE001
            with self._lock:
                self.shield.trip(Trip.IO_ERROR)
                self._write_best_effort_zero()
            if self._log.allows(what):
                self.get_logger().error(f"{what}, 0 V written: {error!r}")

    def _take_samples(self) -> bool:
        """The frames from the device: the first that comes within POLL_S, then every one already
        there; then the tick on the newest good sample, then their publishing. True when one was a
        good sample."""
        device = self.device
        if device is None:
            return False
        data = device.receive(min(POLL_S, self.options.sample_time_s * self.options.device_timeout_periods))
        if data is None:
            return False
        with self._taking:
            return self._take_all(device, data)

    def _take_all(self, device: Device, data: bytes | None) -> bool:
        """`data`, then every frame already there (under `_taking`: stopping waits for it)."""
        good, newest, publish = False, None, []
        while data is not None:
            taken = self._take_sample(data)
            if taken is not None:
                good = True
                sample, published, status = taken
                newest = sample if published else newest
                publish += [partial(self._publish_sample, *sample)] if published else []
                publish += [partial(self._send_status, status)] if status is not None else []
            data = device.receive(0.0)
        if newest is not None and self._sample_sinks:
            self._tick(newest)
        if publish:
            self._publish_later(partial(_call_each, publish))  # one wake of the publisher thread
        return good

    def _tick(self, sample: tuple[int, CalibratedSample]) -> None:
        """The controller in this process on the newest sample; the guard thread watches the time."""
        self._tick_started_s = time.monotonic()
        try:
            with self._zero_volts_on_any_error("the controller in this process failed"):
                for take_sample in self._sample_sinks:
                    take_sample(*sample)
        finally:
            self._tick_started_s = None

    def _take_sample(self, data: bytes) -> tuple[tuple[int, CalibratedSample], bool, ShieldStatus | None] | None:
        """One frame: None unless it is a good sample, else the sample (stamp [ns], reading), whether
        it is published (the node is active) and the status to publish with it (when the shield
        tripped on it, or a status is due)."""
        fresh = self._fresh_frame(data)
        if fresh is None:
            return None
        frame, stamp_ns, now_ns = fresh
        if self.device_silent:
            self.device_silent = False
            self.get_logger().info("device answering again")
        self._last_sequence = frame.sequence
        self.device_watchdog_trips += frame.watchdog and not self.device_watchdog
        self.device_watchdog = frame.watchdog
        reading = self.calibration.calibrated(frame)
        tripped, published = self._protect(frame, stamp_ns, now_ns, reading)
        status_due = tripped or now_ns * 1e-9 - self._last_status_s >= STATUS_PERIOD_S
        return (stamp_ns, reading), published, self._status_message() if status_due else None

    def _fresh_frame(self, data: bytes) -> tuple[SampleFrame, int, int] | None:
        """The frame in `data` if it is an authentic, fresh sample, with its host stamp and the host
        time it came; None when it is refused."""
        now_ns = self._now_ns()
        frame = self._open(data)
        if frame is None:
            return None
        stamp_ns = self._device_clock.host_time_ns(frame.device_time_ns, now_ns)
        if now_ns - stamp_ns > self.options.device_timeout_periods * self.options.sample_time_s * 1e9:
            self.stale_samples += 1  # taken before the device stalled, sent after: not published as news
            if self._log.allows("stale sample"):
                self.get_logger().warning(f"stale sample dropped: taken {(now_ns - stamp_ns) * 1e-6:.1f} ms ago")
            return None
        return frame, stamp_ns, now_ns

    def _protect(self, frame: SampleFrame, stamp_ns: int, now_ns: int, reading: CalibratedSample) -> tuple[bool, bool]:
        """Under the lock: the shield sees the sample and the wire gets its voltage; whether the
        shield tripped on it, and whether the sample is published (the node is active)."""
        with self._lock:
            trips_before = self.shield.total_trips()
            if reading.temperature_c is not None:
                self.shield.temperature(reading.temperature_c, now_ns * 1e-9)
            self._sample_sequences[stamp_ns] = frame.sequence
            if len(self._sample_sequences) > ANSWERABLE_SAMPLES:
                del self._sample_sequences[next(iter(self._sample_sequences))]
            voltage = self.shield.output(now_ns * 1e-9) if self._active else 0.0
            if voltage != self._last_written_v or not self._written_since_sample:
                self._write(voltage)
            self._written_since_sample = False
            return self.shield.total_trips() != trips_before, self._active

    def _open(self, data: bytes) -> SampleFrame | None:
        """The sample in `data` if it is an authentic new one of this session; an Ack opens the session."""
        try:
            frame = self._session.open(data)
        except FrameError as error:
            if error.reason in FORGED:
                self.forged_frames += 1
            elif error.reason == "sequence":
                self.sequence_errors += 1
            else:
                self.malformed_frames += 1
            if self._log.allows(f"frame dropped: {error.reason}"):
                self.get_logger().warning(f"frame dropped: {error}")
            return None
        if frame is None:
            self.device_watchdog = True  # a new session starts held at 0 V
            self.get_logger().info(f"session {self._session.session:#010x} open with the rig "
                                   f"(its watchdog: {self._session.rig_watchdog_s * 1e3:g} ms)")
            with self._lock:
                self._write(0.0)
        return frame

    def _needs_session(self, last_sample_s: float) -> bool:
        """Whether to say Hello now: before the first session, and when the rig has been silent for
        HELLO_INTERVAL_S (it may have restarted, with no session); a shorter stall goes on in the
        session it had. At most one Hello every HELLO_INTERVAL_S."""
        now = time.monotonic()
        if now - self._hello_sent_s < HELLO_INTERVAL_S:
            return False
        return not self._session.established or (self.device_silent and now - last_sample_s >= HELLO_INTERVAL_S)

    def _say_hello(self) -> None:
        with self._lock:
            if self.device is not None:
                self.device.send(self._session.hello())
        self._hello_sent_s = time.monotonic()

    def _on_silence(self) -> None:
        if self._last_sequence is None:  # no sample since configure (a rig not started yet): nothing went stale
            if not self._waiting_reported:
                self._waiting_reported = True
                self.get_logger().info("waiting for the device's first sample")
            return
        if not self.device_silent:
            self.device_silent = True
            self.device_silences += 1
            with self._lock:
                if self._active:
                    self.shield.trip(Trip.IO_ERROR)
                self._write_best_effort_zero()  # a device gone may not take it: the status goes out all the same
            self.get_logger().error(f"device silent: no sample for {self.options.device_timeout_periods} periods; "
                                    "publishing nothing, 0 V written")
            self._publish_later(partial(self._send_status, self._status_message()))

    # -- publishing (the publisher thread) -----------------------------------------------------------
    def _publish_later(self, publish: Callable[[], None]) -> None:
        """From the I/O or the guard thread: published by the publisher thread."""
        while True:
            try:
                self._outbox.put_nowait(publish)
                return
            except queue.Full:
                with contextlib.suppress(queue.Empty):
                    self._outbox.get_nowait()
                self.unpublished += 1
                if self._log.allows("outbox full"):
                    self.get_logger().warning(f"the graph is not taking the bridge's messages: {self.unpublished} "
                                              "dropped, the oldest first")

    def _publish_loop(self) -> None:
        while not self._stop_io.is_set():
            try:
                publish = self._outbox.get(timeout=POLL_S)
            except queue.Empty:
                continue
            publish()

    # -- a controller in this process (the guard thread) ---------------------------------------------
    def _guard_loop(self) -> None:
        """0 V once a tick has run longer than the shield's watchdog (a slow or hung controller):
        the I/O thread, inside the tick, cannot write it. It looks every half watchdog, on a clock
        of its own, so that it wakes no more often whatever the loop does."""
        watchdog_s = self.limits.watchdog_periods * self.options.sample_time_s
        overrun_of: float | None = None  # the start of the tick it last gave 0 V for
        while not self._stop_io.wait(watchdog_s / 2):
            started = self._tick_started_s
            if started is None or started == overrun_of or time.monotonic() - started <= watchdog_s:
                continue
            overrun_of = started
            with self._lock:
                self.shield.trip(Trip.WATCHDOG)
                self._write_best_effort_zero()
            if self._log.allows("tick overrun"):
                self.get_logger().error(f"the controller's tick has run over {watchdog_s * 1e3:g} ms: 0 V written")
            self._publish_later(partial(self._send_status, self._status_message()))

    def _publish_sample(self, stamp_ns: int, reading: CalibratedSample) -> None:
        self.samples += 1
        assert self._sensors is not None
        self._sensors.publish(divmod(stamp_ns, NANOSECONDS_PER_SECOND), reading)

    # -- device output (under the lock) --------------------------------------------------------------
    def _write(self, voltage_v: float) -> None:
        """The command to the rig; without a session none can go, and the rig holds 0 V by itself."""
        if self.device is None:
            return
        if not self._session.established:
            self._last_written_v = 0.0
            return
        self._commands_sent += 1
        output_v = self.calibration.output_v(voltage_v)
        self.device.send(self._session.seal(self._answers, output_v))
        self.shield.applied(output_v * self.calibration.amplifier_gain, self._now_ns() * 1e-9)
        self._last_written_v = voltage_v
        self._written_since_sample = True

    def _write_best_effort_zero(self) -> None:
        try:
            self._write(0.0)
        except OSError:
            self._last_written_v = None  # try again on the next sample

    # -- status --------------------------------------------------------------------------------------
    def _publish_status(self) -> None:
        self._send_status(self._status_message())

    def _send_status(self, msg: ShieldStatus) -> None:
        if self._status is not None:
            self._status.publish(msg)

    def _status_message(self) -> ShieldStatus:
        with self._lock:
            shield = self.shield
            msg = ShieldStatus(last_trip=int(shield.last_trip), last_trip_name=shield.last_trip.name,
                               trips=[shield.trips.get(reason, 0) for reason in Trip],
                               clamped_commands=shield.clamped, active=self._active,
                               over_temperature_latched=shield.latched,
                               wire_guard=shield.guard is not None,
                               modelled_temperature=(math.nan if shield.guard is None else shield.guard.modelled_c),
                               # What the device applies: 0 V while the rig's own watchdog holds it so
                               # (no valid command of this session reached it), whatever was written.
                               output_voltage=(0.0 if self._last_written_v is None or self.device_watchdog
                                               else self._last_written_v),
                               samples=self.samples, malformed_frames=self.malformed_frames,
                               sequence_errors=self.sequence_errors, stale_samples=self.stale_samples,
                               device_silences=self.device_silences,
                               device_silent=self.device_silent, forged_frames=self.forged_frames,
                               device_watchdog=self.device_watchdog,
                               device_watchdog_trips=self.device_watchdog_trips,
                               command_sources=(self._sources.names(topics.VOLTAGE_COMMAND)
                                                if shield.several_sources and self._sources is not None else []),
                               link_errors=0 if self.device is None else self.device.link_errors)
        now_ns = self._now_ns()
        msg.header.stamp = from_nanoseconds(now_ns)
        self._last_status_s = now_ns * 1e-9
        return msg

    def _now_ns(self) -> int:
        """The node's clock. On system time (a rig's always is: ROS time without /clock) read as rcl
        reads it, for a few microseconds less on every sample and command."""
        return int(self.get_clock().now().nanoseconds) if self._sim_time else time.time_ns()


def _call_each(calls: Sequence[Callable[[], None]]) -> None:
    for call in calls:
        call()


def main(args: list[str] | None = None) -> None:
    run_node(HardwareBridgeNode, args)

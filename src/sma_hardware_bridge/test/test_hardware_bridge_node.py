"""The bridge node on a real graph, with a scripted device: what is published, what reaches the
device, and every shield trip giving 0 V at the device."""

import math
import struct
import threading
import time
from pathlib import Path

import pytest
import rclpy
import yaml
from lifecycle_msgs.msg import Transition
from lifecycle_msgs.srv import ChangeState
from rclpy.lifecycle import TransitionCallbackReturn
from rclpy.parameter import Parameter
from rclpy.serialization import serialize_message
from sensor_msgs.msg import Temperature

from sma_beam_model.catalog import load_model
from sma_beam_model.joule import JouleWires
from sma_common import topics
from sma_common.parameters import NodeConfigError
from sma_hardware_bridge.hardware_bridge_node import HardwareBridgeNode
from sma_hardware_bridge.protocol import CommandFrame, SampleFrame
from sma_hardware_bridge.session import RigSession
from sma_hardware_bridge.shield import Trip
from sma_interfaces.msg import ShieldStatus, TipDeflection, VoltageCommand, WirePower
from sma_testing.graph import ros_graph
from sma_testing.scripted_rig import ScriptedDevice

DOMAIN_ID = 23  # this file's graph only
KEY = bytes(range(32))
TIMEOUT_S = 30.0
TS = 0.1  # long enough for a loaded machine to answer within the shield's 3 periods
CALIBRATION = {"laser": {"gain": 0.002}, "voltage_monitor": {"gain": 2.0}, "current_monitor": {"gain": 1.0},
               "temperature": {"gain": 10.0}, "amplifier_gain": 2.0, "output_range_v": 5.0}


def scripted_device():
    return ScriptedDevice(RigSession(KEY, 3 * TS, CALIBRATION["output_range_v"]),
                          lambda frame: CommandFrame.decode(frame, KEY)[1])


@pytest.fixture
def graph(tmp_path):
    with ros_graph(DOMAIN_ID) as made:
        yield (*made, tmp_path)


def spin_until(executor, condition, timeout=TIMEOUT_S):
    deadline = time.monotonic() + timeout
    while not condition() and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.01)
    return condition()


class Controller:
    """A stand-in for the MPC: hears the samples and status, sends (good or bad) commands."""

    def __init__(self, context):
        self.node = rclpy.create_node("controller", context=context)
        self.samples: list[TipDeflection] = []
        self.temperatures: list[Temperature] = []
        self.powers: list[WirePower] = []
        self.status: list[ShieldStatus] = []
        qos = topics.SUBSCRIBER_QOS
        self.node.create_subscription(TipDeflection, topics.TIP_DEFLECTION, self.samples.append, qos)
        self.node.create_subscription(Temperature, topics.WIRE_TEMPERATURE, self.temperatures.append, qos)
        self.node.create_subscription(WirePower, topics.WIRE_POWER, self.powers.append, qos)
        self.node.create_subscription(ShieldStatus, topics.SHIELD_STATUS, self.status.append, qos)
        self.commands = self.node.create_publisher(VoltageCommand, topics.VOLTAGE_COMMAND, topics.STREAM_QOS)

    def command(self, voltage, stamp=None):
        msg = VoltageCommand(voltage=voltage)
        msg.header.stamp = self.samples[-1].header.stamp if stamp is None else stamp
        self.commands.publish(msg)


class Rig:
    """Feeds the scripted device one sample frame per call."""

    def __init__(self, device):
        self.device, self.sequence = device, 0

    def sample(self, temperature_v=5.0, laser_v=1.0, sequence=None, age_s=0.0):
        """A frame taken `age_s` ago (a device that stalled between sampling and sending)."""
        self.sequence += 1
        frame = SampleFrame(self.sequence if sequence is None else sequence, time.monotonic_ns() - int(age_s * 1e9),
                            laser_v, 1.0, 0.5, temperature_v, None)
        self.device.sample(frame)


def calibration_file(folder, calibration=CALIBRATION):
    """The calibration YAML, naming a key file beside it that only its owner can read."""
    key_file = folder / "rig.key"
    if not key_file.exists():
        key_file.write_text(KEY.hex())
        key_file.chmod(0o600)
    path = folder / "rig.yaml"
    path.write_text(yaml.safe_dump({"key_file": "rig.key", **calibration}))
    return path


def bridge_on(graph, calibration=CALIBRATION, activate=True, **parameters):
    context, executor, add, tmp_path = graph
    path = calibration_file(tmp_path, calibration)
    device = scripted_device()
    parameters = {"calibration_file": str(path), "sample_time_s": TS, "device_timeout_periods": 100, **parameters}
    overrides = [Parameter(name, value=value) for name, value in parameters.items()]
    bridge = add(HardwareBridgeNode(device_factory=lambda _options, _calibration: device, context=context,
                                    parameter_overrides=overrides))
    controller = Controller(context)
    add(controller.node)
    assert bridge.trigger_configure() == TransitionCallbackReturn.SUCCESS and device.opened
    assert spin_until(executor, lambda: bridge._session.established and device.written)  # the handshake
    assert spin_until(executor, lambda: controller.commands.get_subscription_count() > 0
                      and bridge._sensors.publishers["deflection"].get_subscription_count() > 0)
    if activate:
        assert bridge.trigger_activate() == TransitionCallbackReturn.SUCCESS
    return executor, bridge, controller, Rig(device), device


def sampled(executor, controller, rig, **sample):
    count = len(controller.samples)
    rig.sample(**sample)
    assert spin_until(executor, lambda: len(controller.samples) > count)


def driving(graph, voltage=4.0, **parameters):
    """An active bridge whose device holds `voltage` (DAQ volts: half of it)."""
    executor, bridge, controller, rig, device = bridge_on(graph, **parameters)
    sampled(executor, controller, rig)
    controller.command(voltage)
    assert spin_until(executor, lambda: device.output_v == voltage / 2)
    return executor, bridge, controller, rig, device


def test_samples_are_published_calibrated_and_stamped_by_the_device_and_the_wire_starts_at_zero(graph):
    executor, _bridge, controller, rig, device = bridge_on(graph)
    assert device.written and device.output_v == 0.0  # configure writes 0 V
    sampled(executor, controller, rig, laser_v=2.5, temperature_v=5.1)
    assert spin_until(executor, lambda: controller.temperatures and controller.powers)
    assert controller.samples[-1].deflection == pytest.approx(0.005)
    assert controller.temperatures[-1].temperature == pytest.approx(51.0)
    assert controller.powers[-1].power == pytest.approx(2.0 * 0.5) and controller.powers[-1].voltage == 2.0
    stamp = controller.samples[-1].header.stamp
    assert controller.powers[-1].header.stamp == stamp == controller.temperatures[-1].header.stamp
    assert abs(stamp.sec + stamp.nanosec * 1e-9 - time.time()) < 5.0  # on the host's clock


def test_without_a_temperature_channel_no_temperature_is_published(graph):
    calibration = {k: v for k, v in CALIBRATION.items() if k != "temperature"}
    executor, bridge, controller, rig, _device = bridge_on(graph, calibration=calibration)
    assert "temperature" not in bridge._sensors.publishers
    sampled(executor, controller, rig)
    assert spin_until(executor, lambda: controller.powers) and controller.temperatures == []


def test_an_inactive_bridge_publishes_and_drives_nothing(graph):
    executor, _bridge, controller, rig, device = bridge_on(graph, activate=False)
    rig.sample()
    written = len(device.written)
    controller.command(4.0, stamp=rclpy.clock.Clock().now().to_msg())
    spin_until(executor, lambda: len(device.written) > written, timeout=1.0)
    assert all(frame.output_v == 0.0 for frame in device.written) and controller.samples == []


def test_shield_status_reports_0_v_while_the_rigs_own_watchdog_holds_the_wire_at_0_v(graph):
    """Never a voltage the device is not applying: while no command frame reaches the rig (lost on
    the link), its own watchdog holds 0 V and says so in its samples, and shield_status reports
    0 V although the bridge goes on writing 4 V."""
    executor, bridge, controller, rig, device = driving(graph, voltage=4.0)
    assert bridge._status_message().output_voltage == 4.0
    device.frames_to_lose = 10**6
    deadline = time.monotonic() + TIMEOUT_S
    while not bridge.device_watchdog:  # the rig's watchdog (3 periods) expires on the rig's own clock
        assert time.monotonic() < deadline, "the rig's watchdog never held"
        sampled(executor, controller, rig)
        controller.command(4.0)
        spin_until(executor, lambda: False, timeout=TS)  # a period between samples, as a rig's
    assert device.lost and device.lost[-1].output_v == 2.0  # 4 V written (DAQ volts: half), never applied
    assert bridge._status_message().output_voltage == 0.0


def test_a_valid_command_reaches_the_device_scaled_and_answering_its_sample(graph):
    executor, _bridge, controller, rig, device = driving(graph, voltage=4.0)
    assert device.written[-1].answers == rig.sequence
    controller.command(20.0)  # beyond the rig's 8 V: clamped
    assert spin_until(executor, lambda: device.output_v == 4.0)


def _raw_command(voltage_bytes):
    good = serialize_message(VoltageCommand(voltage=1.0))
    return good[:-8] + voltage_bytes


@pytest.mark.parametrize("attack", ["nan", "inf", "malformed", "out_of_order", "stale", "future"])
def test_every_bad_command_gives_zero_at_the_device_at_once(graph, attack):
    executor, _bridge, controller, _rig, device = driving(graph)
    stamp = controller.samples[-1].header.stamp
    seconds = stamp.sec + stamp.nanosec * 1e-9
    if attack in ("nan", "inf"):
        controller.command(math.nan if attack == "nan" else math.inf)
    elif attack == "malformed":
        controller.commands.publish(b"\x00\x01\x00\x00garbage")
    elif attack == "out_of_order":  # older than the command accepted
        controller.command(3.0, stamp=rclpy.time.Time(seconds=seconds - 0.5 * TS).to_msg())
    elif attack == "stale":  # newer than the command accepted, but answering a sample 3.5 periods old
        time.sleep(4 * TS)
        controller.command(3.0, stamp=rclpy.time.Time(seconds=seconds + 0.5 * TS).to_msg())
    else:
        controller.command(3.0, stamp=rclpy.time.Time(seconds=time.time() + 10 * TS).to_msg())
    assert spin_until(executor, lambda: device.output_v == 0.0)
    expected = {"nan": Trip.NON_FINITE, "inf": Trip.NON_FINITE, "malformed": Trip.MALFORMED,
                "out_of_order": Trip.OUT_OF_ORDER, "stale": Trip.STALE_STAMP, "future": Trip.FUTURE_STAMP}[attack]
    assert spin_until(executor, lambda: controller.status and controller.status[-1].last_trip == expected)
    assert controller.status[-1].trips[expected] == 1


@pytest.mark.parametrize("attack", ["nan", "inf", "out_of_order", "future"])
def test_a_bad_command_handed_over_directly_gives_zero_at_the_device_as_on_the_topic(graph, attack):
    """The path of a controller in this process (bridge_mpc): the same shield."""
    context, _executor, add, tmp_path = graph
    path = calibration_file(tmp_path)
    device = scripted_device()
    bridge = add(HardwareBridgeNode(device_factory=lambda _options, _calibration: device, context=context,
                                    parameter_overrides=[Parameter("calibration_file", value=str(path)),
                                                         Parameter("sample_time_s", value=TS),
                                                         Parameter("device_timeout_periods", value=100)]))
    take_command = bridge.take_commands_directly()
    assert bridge.trigger_configure() == TransitionCallbackReturn.SUCCESS
    assert spin_until(_executor, lambda: bridge._session.established)
    assert bridge.trigger_activate() == TransitionCallbackReturn.SUCCESS
    assert f"/{topics.VOLTAGE_COMMAND}" not in {s.topic_name for s in bridge.subscriptions}  # the call only
    now = time.time()

    def command(voltage, stamp_s):
        stamp = rclpy.time.Time(seconds=stamp_s).to_msg()
        take_command((stamp.sec, stamp.nanosec, voltage))

    command(4.0, now)
    assert device.output_v == 2.0  # DAQ volts: half of it
    if attack in ("nan", "inf"):
        command(math.nan if attack == "nan" else math.inf, now)
    elif attack == "out_of_order":
        command(3.0, now - 0.5 * TS)
    else:
        command(3.0, now + 10 * TS)
    assert device.output_v == 0.0  # at once: the call writes to the device
    expected = {"nan": Trip.NON_FINITE, "inf": Trip.NON_FINITE, "out_of_order": Trip.OUT_OF_ORDER,
                "future": Trip.FUTURE_STAMP}[attack]
    assert bridge.shield.last_trip == expected


def test_a_second_command_publisher_gives_zero_is_reported_by_name_and_control_resumes_when_it_leaves(graph):
    """A rogue process publishing 100 V on voltage_command: neither it nor the controller is
    obeyed while both are there; once it is gone, the controller's next command drives."""
    executor, bridge, controller, rig, device = driving(graph, voltage=4.0)
    context = graph[0]
    rogue = rclpy.create_node("rogue", context=context)
    rogue_commands = rogue.create_publisher(VoltageCommand, topics.VOLTAGE_COMMAND, topics.STREAM_QOS)
    executor.add_node(rogue)
    assert spin_until(executor, lambda: device.output_v == 0.0 and bridge.shield.several_sources)
    assert spin_until(executor, lambda: controller.status and controller.status[-1].last_trip == Trip.SEVERAL_SOURCES)
    assert controller.status[-1].command_sources == ["/controller", "/rogue"]
    for _ in range(3):
        sampled(executor, controller, rig)
        msg = VoltageCommand(voltage=100.0)
        msg.header.stamp = controller.samples[-1].header.stamp
        rogue_commands.publish(msg)
        controller.command(4.0)
        spin_until(executor, lambda: False, timeout=TS)
        assert device.output_v == 0.0
    executor.remove_node(rogue)
    rogue.destroy_node()
    assert spin_until(executor, lambda: not bridge.shield.several_sources)
    sampled(executor, controller, rig)
    controller.command(4.0)
    assert spin_until(executor, lambda: device.output_v == 2.0)
    assert bridge.shield.trips[Trip.SEVERAL_SOURCES] == 1


def test_the_watchdog_gives_zero_within_its_periods_when_commands_stop(graph):
    executor, _bridge, controller, rig, device = driving(graph)
    last_command = time.monotonic()
    while device.output_v != 0.0 and time.monotonic() - last_command < TIMEOUT_S:
        sampled(executor, controller, rig)  # the rig keeps sampling; nothing answers
        time.sleep(TS)
    waited = time.monotonic() - last_command
    assert device.output_v == 0.0 and waited >= 3 * TS
    assert spin_until(executor, lambda: controller.status and controller.status[-1].last_trip == Trip.WATCHDOG)


def test_a_lost_zero_frame_is_written_again_on_the_next_sample(graph):
    """A datagram lost on the way, or a serial frame the line corrupted: the device gets a command
    on every sample nobody answered, so it does not hold the voltage before the loss."""
    executor, _bridge, controller, rig, device = driving(graph)
    device.frames_to_lose = 1_000_000  # the link loses every command frame from now ...
    while not (device.lost and device.lost[-1].output_v == 0.0):
        sampled(executor, controller, rig)  # nothing answers: the watchdog trips
        time.sleep(TS)
    device.frames_to_lose = 0  # ... until the shield's 0 V is lost
    assert device.output_v == 2.0  # the device still holds the voltage before the loss
    sampled(executor, controller, rig)
    assert device.output_v == 0.0 and device.written[-1].sequence > device.lost[-1].sequence
    written = len(device.written)
    for _ in range(3):
        sampled(executor, controller, rig)
    assert len(device.written) == written + 3  # one command a sample while nobody answers


def test_over_temperature_latches_zero_until_below_the_reenable_level(graph):
    executor, _bridge, controller, rig, device = driving(graph)
    sampled(executor, controller, rig, temperature_v=6.1)  # 61 degC > 60
    assert spin_until(executor, lambda: device.output_v == 0.0)
    controller.command(4.0)
    sampled(executor, controller, rig, temperature_v=5.7)  # 57 degC: still latched
    controller.command(4.0)
    spin_until(executor, lambda: device.output_v != 0.0, timeout=0.5)
    assert device.output_v == 0.0
    for _ in range(9):  # 54 degC, but a run of ten such readings opens the latch: nine are not enough
        sampled(executor, controller, rig, temperature_v=5.4)
        controller.command(4.0)
    spin_until(executor, lambda: device.output_v != 0.0, timeout=0.5)
    assert device.output_v == 0.0
    sampled(executor, controller, rig, temperature_v=5.4)  # the tenth: open again
    controller.command(4.0)
    assert spin_until(executor, lambda: device.output_v == 2.0)
    assert spin_until(executor, lambda: controller.status and controller.status[-1].trips[Trip.OVER_TEMPERATURE] == 1)


def test_a_stuck_temperature_channel_cannot_heat_the_wire_past_the_wire_models_cutoff(graph):
    """The rig's channel says 50 degC whatever happens while the controller holds 8 V: the wire
    model, fed only by the voltages written, gives 0 V before the true wire (the same model,
    without the guard's margins) passes the cutoff + 2 K, and reports it."""
    executor, bridge, controller, rig, device = driving(graph, voltage=8.0, wire_model_file="paper-eq29",
                                                        wire_ambient_c=22.0)
    guard = bridge.shield.guard
    assert guard is not None
    wire = JouleWires.from_eq5(load_model("paper-eq29").thermal, TS)
    true_k, held_v, since = 50.0 - 22.0, 0.0, time.monotonic()  # the hotter (positive) wire, exactly
    peak_k, periods = true_k, 0
    while device.output_v != 0.0 or periods == 0:
        assert periods < 2000, "the wire model never tripped"
        periods += 1
        sampled(executor, controller, rig, temperature_v=5.0)  # stuck at 50 degC
        controller.command(8.0)
        spin_until(executor, lambda: bridge._answers == rig.sequence, timeout=5 * TS)
        now = time.monotonic()
        decay = math.exp(-wire.cooling_per_s * (now - since))
        true_k = true_k * decay + max(held_v, 0.0) ** 2 / wire.resistance_ohm * (1 - decay) / (
            wire.cooling_per_s * wire.heat_capacity_j_k)
        peak_k, since = max(peak_k, true_k), now
        held_v = device.output_v * CALIBRATION["amplifier_gain"]  # from now to the next period
    assert bridge.shield.last_trip in (Trip.MODEL_OVER_TEMPERATURE, Trip.SENSOR_DISAGREES)
    assert 50.0 < 22.0 + peak_k <= 60.0 + 2.0, peak_k  # it heated, then stopped in time
    assert spin_until(executor, lambda: controller.status and controller.status[-1].wire_guard
                      and controller.status[-1].modelled_temperature > 50.0)


def test_malformed_or_repeated_sample_frames_are_counted_dropped_and_the_bridge_keeps_running(graph):
    executor, bridge, controller, rig, device = bridge_on(graph)
    sampled(executor, controller, rig)
    good = device.rig.seal_sample(SampleFrame(rig.sequence + 1, 0, 1.0, 1.0, 1.0, 5.0, None), time.monotonic())
    garbage = [good[:-1], good + b"\0", b"garbage", b"", b"XXXX" + good[4:],
               good[:4] + b"\x01" + good[5:]]
    forged = [good[:24] + struct.pack("<d", math.nan) + good[32:],  # an edit the MAC catches
              SampleFrame(2**30, 0, 1.0, 1.0, 1.0, 5.0, None).encode(device.rig.session, bytes(32)),
              SampleFrame(2**30, 0, 1.0, 1.0, 1.0, 5.0, None).encode(device.rig.session ^ 1, KEY)]
    for data in garbage + forged:
        device.incoming.put(data)
    rig.sample(sequence=rig.sequence)  # repeated
    rig.sample(sequence=rig.sequence - 5)  # older
    count = len(controller.samples)
    rig.sequence += 1
    sampled(executor, controller, rig)  # a good one after all that
    assert len(controller.samples) == count + 1
    assert bridge.malformed_frames == len(garbage) and bridge.sequence_errors == 2
    assert bridge.forged_frames == len(forged)


def test_a_device_that_has_not_started_is_not_silent(graph):
    """A rig whose clock starts after the bridge is configured (a run starts it last) trips nothing."""
    executor, bridge, _controller, _rig, device = bridge_on(graph, device_timeout_periods=1)
    assert not spin_until(executor, lambda: bridge.device_silent, timeout=10 * TS)  # 10 timeouts long
    assert not bridge.device_silent and bridge.device_silences == 0 and bridge.shield.total_trips() == 0
    assert device.output_v == 0.0


def test_a_sample_that_comes_long_after_it_was_taken_is_counted_and_not_published(graph):
    executor, bridge, controller, rig, _device = driving(graph)
    count = len(controller.samples)
    rig.sample(age_s=10 * TS)  # 10 periods late: within device_timeout_periods (100 here), published
    rig.sample(age_s=200 * TS)  # taken 200 periods ago, sent now: dropped
    rig.sample()
    assert spin_until(executor, lambda: len(controller.samples) == count + 2)
    assert spin_until(executor, lambda: bridge.stale_samples == 1) and bridge.samples == count + 2


def test_a_silent_device_is_reported_nothing_stale_is_published_and_the_wire_gets_zero(graph):
    executor, bridge, controller, rig, device = driving(graph, device_timeout_periods=3)
    count = len(controller.samples)
    assert spin_until(executor, lambda: controller.status and controller.status[-1].device_silent)
    assert device.output_v == 0.0 and len(controller.samples) == count
    assert controller.status[-1].last_trip == Trip.IO_ERROR
    sampled(executor, controller, rig)  # answering again
    assert not bridge.device_silent


@pytest.mark.parametrize("transition", ["deactivate", "cleanup", "shutdown"])
def test_zero_is_written_on_every_way_out(graph, transition):
    _executor, bridge, _controller, _rig, device = driving(graph)
    if transition == "deactivate":
        assert bridge.trigger_deactivate() == TransitionCallbackReturn.SUCCESS
    elif transition == "cleanup":
        bridge.trigger_deactivate()
        device.written.append(CommandFrame(0, 0, 9.9))  # so that the 0 V must come from cleanup
        assert bridge.trigger_cleanup() == TransitionCallbackReturn.SUCCESS
        assert not device.opened
    else:
        assert bridge.trigger_shutdown() == TransitionCallbackReturn.SUCCESS
    assert device.output_v == 0.0


def test_a_bad_calibration_file_is_refused_naming_the_field(graph, tmp_path: Path):
    context, _executor, _add, _ = graph
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump({**CALIBRATION, "laser": {"gain": 0.0}}))
    with pytest.raises(NodeConfigError, match=r"laser\.gain: must not be zero"):
        HardwareBridgeNode(context=context, parameter_overrides=[Parameter("calibration_file", value=str(path))])
    with pytest.raises(NodeConfigError, match="calibration_file: required"):
        HardwareBridgeNode(context=context)


def test_a_wire_model_file_that_is_no_model_is_refused_in_one_line(graph):
    context, _executor, _add, tmp_path = graph
    overrides = [Parameter("calibration_file", value=str(calibration_file(tmp_path))),
                 Parameter("wire_model_file", value=str(tmp_path / "no-such-model.yaml"))]
    with pytest.raises(NodeConfigError, match=r"hardware_bridge: .*no-such-model") as refused:
        HardwareBridgeNode(context=context, parameter_overrides=overrides)
    assert "\n" not in str(refused.value)


def test_the_rigs_limits_cannot_be_changed_live(graph):
    _executor, bridge, _controller, _rig, _device = bridge_on(graph)
    for name, value in (("voltage_max_v", 100.0), ("cutoff_c", 200.0), ("watchdog_periods", 1000)):
        assert not bridge.set_parameters([Parameter(name, value=value)])[0].successful, name
    assert bridge.shield.limits.voltage_max_v == 8.0


def test_an_impossible_transition_is_refused_and_the_bridge_stays_in_its_state(graph):
    """rclpy 7.1.6 raises from the change_state service for it, which would end the process."""
    context, executor, add, tmp_path = graph
    path = calibration_file(tmp_path)
    bridge = add(HardwareBridgeNode(device_factory=lambda _options, _calibration: scripted_device(), context=context,
                                    parameter_overrides=[Parameter("calibration_file", value=str(path))]))
    caller = add(rclpy.create_node("caller", context=context))
    client = caller.create_client(ChangeState, "/hardware_bridge/change_state")
    assert client.wait_for_service(timeout_sec=TIMEOUT_S)
    for label in ("activate", "deactivate", "cleanup"):
        future = client.call_async(ChangeState.Request(transition=Transition(label=label)))
        assert spin_until(executor, future.done) and not future.result().success, label
        assert bridge._state_machine.current_state[1] == "unconfigured"


def test_stopping_publishes_every_sample_taken_and_a_final_status_that_counts_them(graph):
    """The publisher thread is held while the rig sends 20 samples; stopping (SIGINT's path) waits
    for it to publish them all before it goes, and the last status says how many there were, so a
    recorder's tail can be checked against it."""
    executor, bridge, controller, rig, _device = bridge_on(graph)
    gate, publish_sample = threading.Event(), bridge._publish_sample

    def held(*sample):
        gate.wait(timeout=TIMEOUT_S)
        publish_sample(*sample)

    bridge._publish_sample = held
    for _ in range(20):
        rig.sample()
    # All taken from the device (in one go or several), none published: the publisher thread holds them.
    assert spin_until(executor, lambda: rig.device.incoming.empty() and bridge._last_sequence == rig.sequence)
    assert not controller.samples
    gate.set()
    bridge.stop_safely()
    assert spin_until(executor, lambda: len(controller.samples) == 20 and controller.status
                      and controller.status[-1].last_trip_name == "STOPPED")
    assert controller.status[-1].samples == 20

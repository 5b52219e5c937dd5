"""`bridge_mpc`'s one hot thread, against a scripted rig: it gives the commands the bridge and the
MPC give through the graph on the same samples, and a tick that overruns or fails still leaves
the device at 0 V within the shield's watchdog."""

import threading
import time
from pathlib import Path

import pytest
from ament_index_python.packages import get_package_share_directory
from rclpy.lifecycle import TransitionCallbackReturn
from rclpy.parameter import Parameter

from sma_beam_model.catalog import load_scenario
from sma_beam_model.plant import make_plant
from sma_bringup.composition import connect
from sma_hardware_bridge.calibration import Calibration, load_calibration, with_new_key
from sma_hardware_bridge.hardware_bridge_node import HardwareBridgeNode
from sma_hardware_bridge.protocol import CommandFrame, SampleFrame
from sma_hardware_bridge.session import RigSession
from sma_hardware_bridge.shield import Trip
from sma_mpc_controller.mpc_node import MpcNode
from sma_testing.graph import ros_graph
from sma_testing.scripted_rig import ScriptedDevice

DOMAIN_ID = 35  # this file's graph only
TIMEOUT_S = 30.0
SCENARIO = "paper-simulation"
SAMPLES = 100


def _calibration(folder: Path) -> tuple[Path, Calibration]:
    path = with_new_key(Path(get_package_share_directory("sma_hardware_bridge")) / "config" / "virtual_rig.yaml",
                        folder)
    return path, load_calibration(path)


def _recorded_samples(calibration: Calibration, count: int) -> list[tuple[float, ...]]:
    """DAQ volts (laser, voltage and current monitors, temperature, power) of the scenario's plant
    left to itself: a stream of samples that does not depend on the commands, so that both layouts
    see the same one."""
    loaded = load_scenario(SCENARIO)
    plant = make_plant(loaded.scenario, loaded.models)
    steps = round(loaded.scenario.sample_time_s / plant.step_s)
    c = calibration
    assert c.temperature is not None and c.power is not None
    samples = []
    for _ in range(count):
        out = plant.measure()
        samples.append(tuple((value - channel.offset) / channel.gain for channel, value in (
            (c.laser, out.deflection_m), (c.voltage_monitor, out.voltage_v), (c.current_monitor, out.current_a),
            (c.temperature, out.temperature_c), (c.power, out.power_w))))
        for _step in range(steps):
            plant.advance(0.0, plant.step_s)
    return samples


def _nodes(context, calibration_path: Path, calibration: Calibration, period_s: float):
    watchdog_s = calibration.watchdog_s(period_s)
    device = ScriptedDevice(RigSession(calibration.key, watchdog_s, calibration.output_range_v),
                            lambda frame: CommandFrame.decode(frame, calibration.key)[1])
    bridge = HardwareBridgeNode(device_factory=lambda _options, _calibration: device, context=context,
                                parameter_overrides=[Parameter("calibration_file", value=str(calibration_path)),
                                                     Parameter("sample_time_s", value=period_s),
                                                     Parameter("device_timeout_periods", value=100)])
    mpc = MpcNode(context=context, parameter_overrides=[Parameter("scenario", value=SCENARIO)])
    return device, bridge, mpc


def _spin_until(executor, condition, what):
    deadline = time.monotonic() + TIMEOUT_S
    while not condition():
        assert time.monotonic() < deadline, what
        executor.spin_once(timeout_sec=0.01)


def _bring_up(executor, device, bridge, mpc):
    for node in (mpc, bridge):
        assert node.trigger_configure() == TransitionCallbackReturn.SUCCESS, node.get_name()
    _spin_until(executor, lambda: bridge._session.established, "the session with the rig")
    for node in (mpc, bridge):
        assert node.trigger_activate() == TransitionCallbackReturn.SUCCESS, node.get_name()


def _answers(device: ScriptedDevice) -> dict[int, float]:
    """The first command the device got answering each sample sequence: DAQ volts."""
    answers: dict[int, float] = {}
    for command in device.written:
        answers.setdefault(command.answers, command.output_v)
    return answers


def _run(composed: bool, calibration_path: Path, calibration: Calibration,
         samples: list[tuple[float, ...]]) -> dict[int, float]:
    """The samples fed one per period, each once the previous one was answered; what the device got."""
    period_s = load_scenario(SCENARIO).scenario.sample_time_s
    with ros_graph(DOMAIN_ID) as (context, executor, add):
        device, bridge, mpc = _nodes(context, calibration_path, calibration, period_s)
        add(bridge)
        add(mpc)
        if composed:
            connect([bridge, mpc])
        _bring_up(executor, device, bridge, mpc)
        if not composed:
            _spin_until(executor, lambda: bridge._sensors.publishers["deflection"].get_subscription_count() > 0
                        and mpc._command_pub.get_subscription_count() > 0, "the topics matched")
        done = threading.Event()

        def feed():
            for sequence, values in enumerate(samples, start=1):
                due = time.monotonic() + period_s
                device.sample(SampleFrame(sequence, time.monotonic_ns(), *values))
                deadline = time.monotonic() + TIMEOUT_S
                while sequence not in _answers(device) and time.monotonic() < deadline:
                    time.sleep(period_s / 20)
                time.sleep(max(due - time.monotonic(), 0.0))
            done.set()

        feeder = threading.Thread(target=feed, name="scripted-rig")
        feeder.start()
        _spin_until(executor, done.is_set, "every sample answered")
        feeder.join()
        mpc.trigger_deactivate()
        return _answers(device)


def test_the_one_thread_loop_gives_the_commands_the_loop_through_the_graph_gives_on_the_same_samples(tmp_path):
    calibration_path, calibration = _calibration(tmp_path)
    samples = _recorded_samples(calibration, SAMPLES)
    composed = _run(True, calibration_path, calibration, samples)
    through_the_graph = _run(False, calibration_path, calibration, samples)
    sequences = range(1, SAMPLES + 1)
    assert all(sequence in composed and sequence in through_the_graph for sequence in sequences)
    assert any(composed[sequence] != 0.0 for sequence in sequences)  # the MPC drove the wire
    assert [composed[s] for s in sequences] == [through_the_graph[s] for s in sequences]


@pytest.mark.parametrize("failure", ["overrun", "raises"])
def test_a_tick_that_overruns_or_fails_leaves_the_device_at_zero_within_the_watchdog(tmp_path, failure):
    """The MPC's solve held for seconds (a solver stand-in that blocks), or its tick raising: the I/O
    thread is inside the tick, yet 0 V reaches the device within the shield's watchdog (the guard
    thread looks every half watchdog); the late command of the overrun is refused as stale, and the
    next sample drives again."""
    calibration_path, calibration = _calibration(tmp_path)
    period_s = 0.1  # a watchdog of 0.3 s: long beside a loaded machine's scheduling
    watchdog_s = 3 * period_s
    values = _recorded_samples(calibration, 1)[0]
    with ros_graph(DOMAIN_ID) as (context, executor, add):
        device, bridge, mpc = _nodes(context, calibration_path, calibration, period_s)
        add(bridge)
        add(mpc)
        connect([bridge, mpc])
        _bring_up(executor, device, bridge, mpc)
        sequence = [0]

        def sample():
            sequence[0] += 1
            device.sample(SampleFrame(sequence[0], time.monotonic_ns(), *values))

        sample()
        _spin_until(executor, lambda: _answers(device).get(1, 0.0) != 0.0, "the MPC driving the wire")
        controller = mpc.controller
        release = threading.Event()
        if failure == "overrun":
            solve = controller.solver.solve
            controller.solver.solve = lambda: release.wait(TIMEOUT_S) and solve()
        else:
            def fail(*_args):
                raise RuntimeError("the controller died")
            controller.step = fail
        fed_at = time.monotonic()
        sample()
        _spin_until(executor, lambda: device.output_v == 0.0, "0 V at the device")
        zero_after_s = device.written_at[-1] - fed_at
        if failure == "overrun":
            assert not release.is_set() and bridge._tick_started_s is not None  # still inside the tick
            assert watchdog_s <= zero_after_s <= 1.5 * watchdog_s + 0.5  # the guard's half-watchdog look, and slack
            assert bridge.shield.last_trip == Trip.WATCHDOG
            release.set()
            _spin_until(executor, lambda: bridge._tick_started_s is None, "the tick's end")
            assert bridge.shield.last_trip == Trip.STALE_STAMP and device.output_v == 0.0  # its command came late
        else:
            assert zero_after_s < watchdog_s and bridge.shield.last_trip == Trip.IO_ERROR  # at once
            del controller.step
        sample()
        _spin_until(executor, lambda: device.output_v != 0.0, "the next sample driving again")

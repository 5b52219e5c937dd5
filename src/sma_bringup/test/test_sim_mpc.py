"""`sim_mpc`'s nodes in-process with real rclpy: between the simulator and the MPC of one process
samples and commands go by direct call, and every message is still published for the others."""

import math
import time

import rclpy
from rclpy.experimental import EventsExecutor
from rclpy.parameter import Parameter
from sensor_msgs.msg import Temperature

from sma_beam_model.plant import PlantOutput
from sma_bringup.composition import connect
from sma_common import topics
from sma_common.sensors import SENSOR_TOPICS
from sma_interfaces.msg import MpcDiagnostics, TipDeflection, VoltageCommand, WirePower
from sma_mpc_controller.mpc_node import WATCHDOG_PERIODS, MpcNode
from sma_plant_sim.plant_sim_node import LOCKSTEP_TICKS_PER_TURN, PlantSimNode
from sma_testing.graph import ros_graph

DOMAIN_ID = 25  # this file's graph only
TIMEOUT_S = 120.0


def test_the_composed_simulator_and_mpc_run_the_loop_by_direct_calls_and_publish_every_message():
    with ros_graph(DOMAIN_ID, EventsExecutor) as (context, executor, add):
        # The listener stands for the recorder: the plant starts once it and the MPC take samples.
        plant = PlantSimNode(context=context, parameter_overrides=[
            Parameter("autostart", value=True), Parameter("expected_subscribers", value=2)])
        mpc = MpcNode(context=context, parameter_overrides=[Parameter("use_sim_time", value=True)])
        listener = rclpy.create_node("listener", context=context)
        samples: list[TipDeflection] = []
        commands: list[VoltageCommand] = []
        listener.create_subscription(TipDeflection, topics.TIP_DEFLECTION, samples.append, topics.RECORDER_QOS)
        for msg_type, topic in ((Temperature, topics.WIRE_TEMPERATURE), (WirePower, topics.WIRE_POWER)):
            listener.create_subscription(msg_type, topic, lambda _: None, topics.RECORDER_QOS)
        listener.create_subscription(VoltageCommand, topics.VOLTAGE_COMMAND, commands.append, topics.RECORDER_QOS)
        nodes = [plant, mpc, listener]
        for node in nodes:
            add(node)
        connect([plant, mpc])
        mpc.trigger_configure()
        mpc.trigger_activate()
        ticks = plant.sim.ticks
        deadline = time.monotonic() + TIMEOUT_S
        advanced = []  # ticks per turn of the executor
        while not (plant.finished and len(commands) >= ticks):
            assert time.monotonic() < deadline, f"{plant.sim.tick} of {ticks} ticks, {len(commands)} commands heard"
            before = plant.sim.tick
            executor.spin_once(timeout_sec=0.1)
            advanced.append(plant.sim.tick - before)

        # No subscription carried the loop: the MPC subscribes to no sensor, the plant to no command.
        assert not {s.topic_name for s in mpc.subscriptions} & {f"/{t}" for t in SENSOR_TOPICS}
        assert f"/{topics.VOLTAGE_COMMAND}" not in {s.topic_name for s in plant.subscriptions}
        assert topics.CLOCK not in {s.topic_name for s in mpc.subscriptions}  # each sample sets its clock
        # Yet every sample had its answer (lockstep advances on nothing else), and the listener
        # heard every sample and every command, each command stamped with the sample it answers.
        assert plant.sim.tick == ticks
        assert [c.header.stamp for c in commands[:ticks]] == [s.header.stamp for s in samples[:ticks]]
        assert len({(c.header.stamp.sec, c.header.stamp.nanosec) for c in commands[:ticks]}) == ticks
        assert any(c.voltage != 0.0 for c in commands)
        # The answers were applied in turn, in batches, and the executor had its turns between:
        # one callback applies an answer, and the ticks it sets off run at most a batch on.
        assert 1 < max(advanced) <= LOCKSTEP_TICKS_PER_TURN + 1


class _Source:
    """A simulator stand-in for the direct path: holds the MPC's take_sample once it attaches."""

    guards_the_wire = False

    def __init__(self):
        self.take_sample = None

    def attach(self, take_sample):
        self.take_sample = take_sample

    def detach(self, _take_sample):
        self.take_sample = None


def test_garbage_handed_over_the_direct_path_gets_zero_volts_as_on_a_topic():
    with ros_graph(DOMAIN_ID) as (context, _executor, add):
        # On sim time, as in lockstep: each sample sets the clock, so its stamp is never stale or early.
        mpc = add(MpcNode(context=context, parameter_overrides=[Parameter("use_sim_time", value=True)]))
        source, commands = _Source(), []
        mpc.take_samples_from(source)
        mpc.hand_commands_to(commands.append)
        mpc.trigger_configure()
        mpc.trigger_activate()
        assert source.take_sample is not None
        period_ns = 10_000_000  # paper-simulation's Ts
        good = (50.0, 0.5, 0.001)
        garbage = [(math.nan, 0.5, 0.001), (50.0, math.inf, 0.001), (50.0, 0.5, 5.0), (500.0, 0.5, 0.001)]
        for k, (temperature, power, deflection) in enumerate([good, *garbage]):
            source.take_sample((k + 1) * period_ns, PlantOutput(deflection, temperature, power, 0.0, 0.0))
        assert len(commands) == 1 + len(garbage)
        assert commands[0][2] != 0.0  # a good sample: the controller acts on it (sec, nanosec, voltage)
        assert [voltage for _, _, voltage in commands[1:]] == [0.0] * len(garbage)


def test_the_watchdog_counts_in_the_diagnostics_only_the_zeros_it_published():
    with ros_graph(DOMAIN_ID, EventsExecutor) as (context, executor, add):
        mpc = MpcNode(context=context)  # real time: the watchdog runs
        listener = rclpy.create_node("listener", context=context)
        diagnostics: list[MpcDiagnostics] = []
        listener.create_subscription(MpcDiagnostics, topics.MPC_DIAGNOSTICS, diagnostics.append, topics.RECORDER_QOS)
        source, commands = _Source(), []
        watchdog_timeout_s = WATCHDOG_PERIODS * mpc.config.scenario.sample_time_s

        def sample():
            """A sample now; its tick runs in this call (the direct path), its command is handed over."""
            now = mpc.get_clock().now()
            source.take_sample(now.nanoseconds, PlantOutput(0.001, 50.0, 0.5, 0.0, 0.0))
            return now.seconds_nanoseconds()

        def wait_without_spinning(condition):
            """As a stalled executor would: no silence tick, no callback; only the watchdog's thread runs."""
            deadline = time.monotonic() + TIMEOUT_S
            while not condition():
                assert time.monotonic() < deadline
                time.sleep(0.001)

        def tick_answering(stamp):
            deadline = time.monotonic() + TIMEOUT_S
            while not (found := [d for d in diagnostics if (d.header.stamp.sec, d.header.stamp.nanosec) == stamp]):
                assert time.monotonic() < deadline
                executor.spin_once(timeout_sec=0.01)
            return found[0]

        for node in (mpc, listener):
            add(node)
        mpc.take_samples_from(source)
        mpc.hand_commands_to(commands.append)
        mpc.trigger_configure()
        mpc.trigger_activate()
        # Silent before any sample, for several timeouts: the watchdog wakes, but there is no
        # voltage on the wire to undo, so it publishes nothing and counts nothing.
        activated = time.monotonic()
        wait_without_spinning(lambda: time.monotonic() > activated + 4 * watchdog_timeout_s)
        assert commands == []
        first = sample()
        wait_without_spinning(lambda: len(commands) >= 3)  # after a sample: 0 V, twice
        second = sample()
        zeros = commands[1:-1]
        assert [voltage for _, _, voltage in zeros] == [0.0] * len(zeros) and commands[0][2] != 0.0
        assert tick_answering(first).watchdog_trips == 0
        assert tick_answering(second).watchdog_trips == len(zeros)

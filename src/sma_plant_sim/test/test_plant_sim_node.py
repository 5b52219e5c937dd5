"""plant_sim_node on a real graph: one command source only, as the actuator side of the safety contract."""

import time

import rclpy
from rclpy.parameter import Parameter
from rclpy.serialization import serialize_message
from sensor_msgs.msg import Temperature

from sma_common import topics
from sma_interfaces.msg import TipDeflection, VoltageCommand, WirePower
from sma_plant_sim.plant_sim_node import PlantSimNode
from sma_testing.graph import graph_fixture

DOMAIN_ID = 24  # this file's graph only
TIMEOUT_S = 30.0
CONTROLLER_V = 2.0


graph = graph_fixture(DOMAIN_ID)


def spin_until(executor, condition, timeout=TIMEOUT_S):
    deadline = time.monotonic() + timeout
    while not condition() and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.01)
    return condition()


def test_a_second_command_publisher_gives_zero_until_it_leaves(graph):
    """Real time: a controller answering every sample with 2 V, then a rogue publisher of 100 V:
    the plant applies 0 V while both publish, and the controller's 2 V again once the rogue is gone."""
    context, executor, add = graph
    plant = add(PlantSimNode(context=context, parameter_overrides=[
        Parameter("lockstep", value=False), Parameter("autostart", value=True)]))
    controller = add(rclpy.create_node("controller", context=context))
    commands = controller.create_publisher(VoltageCommand, topics.VOLTAGE_COMMAND, topics.STREAM_QOS)

    def answer(sample):
        commands.publish(VoltageCommand(header=sample.header, voltage=CONTROLLER_V))

    controller.create_subscription(TipDeflection, topics.TIP_DEFLECTION, answer, topics.SUBSCRIBER_QOS)
    applied: list[float] = []
    controller.create_subscription(WirePower, topics.WIRE_POWER, lambda msg: applied.append(msg.voltage),
                                   topics.SUBSCRIBER_QOS)
    assert spin_until(executor, lambda: applied and applied[-1] == CONTROLLER_V)

    rogue = rclpy.create_node("rogue", context=context)
    executor.add_node(rogue)
    rogue_commands = rogue.create_publisher(VoltageCommand, topics.VOLTAGE_COMMAND, topics.STREAM_QOS)
    rogue.create_timer(0.001, lambda: rogue_commands.publish(VoltageCommand(voltage=100.0)))
    assert spin_until(executor, lambda: plant._sources.several)
    seen = len(applied)
    assert spin_until(executor, lambda: len(applied) > seen + 20)
    assert all(voltage == 0.0 for voltage in applied[seen + 1:])  # the sample in flight may carry 2 V
    assert plant._sources.names(topics.VOLTAGE_COMMAND) == ["/controller", "/rogue"]

    executor.remove_node(rogue)
    rogue.destroy_node()
    assert spin_until(executor, lambda: not plant._sources.several)
    assert spin_until(executor, lambda: applied[-1] == CONTROLLER_V) and max(applied) <= 8.0


def _controller_answering(context, executor, add, lockstep: bool, answers):
    """The simulator (real time or lockstep) and a controller that answers every sample with the
    raw messages `answers(sample)` gives; the voltages the plant applied, as its wire_power reports."""
    plant = add(PlantSimNode(context=context, parameter_overrides=[
        Parameter("lockstep", value=lockstep), Parameter("autostart", value=True),
        Parameter("expected_subscribers", value=1)]))
    controller = add(rclpy.create_node("controller", context=context))
    commands = controller.create_publisher(VoltageCommand, topics.VOLTAGE_COMMAND, topics.STREAM_QOS)

    def answer(sample):
        for data in answers(sample):
            commands.publish(data)

    controller.create_subscription(TipDeflection, topics.TIP_DEFLECTION, answer, topics.SUBSCRIBER_QOS)
    controller.create_subscription(Temperature, topics.WIRE_TEMPERATURE, lambda _: None, topics.SUBSCRIBER_QOS)
    applied: list[float] = []
    controller.create_subscription(WirePower, topics.WIRE_POWER, lambda msg: applied.append(msg.voltage),
                                   topics.SUBSCRIBER_QOS)
    return plant, applied


def _command_bytes(sample, voltage: float) -> bytes:
    return serialize_message(VoltageCommand(header=sample.header, voltage=voltage))


def test_a_malformed_command_in_real_time_gives_zero_volts(graph):
    """Each sample answered with 2 V and then bytes that are no VoltageCommand: the 2 V never
    stands, as the bridge's shield gives 0 V for a command it cannot read."""
    context, executor, add = graph
    _, applied = _controller_answering(context, executor, add, False,
                                       lambda sample: [_command_bytes(sample, CONTROLLER_V), b"\x00\x01\x00\x00junk"])
    assert spin_until(executor, lambda: len(applied) > 50)
    assert max(abs(voltage) for voltage in applied) == 0.0


def test_a_malformed_command_in_lockstep_is_ignored_and_the_answer_after_it_drives(graph):
    context, executor, add = graph
    plant, applied = _controller_answering(context, executor, add, True,
                                           lambda sample: [b"junk", _command_bytes(sample, CONTROLLER_V)])
    assert spin_until(executor, lambda: len(applied) > 50)
    assert plant.sim.tick >= 50 and applied[1:] == [CONTROLLER_V] * (len(applied) - 1)

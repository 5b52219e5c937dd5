"""The MPC node in-process with real rclpy: lifecycle, parameters, and a tick from a measurement."""

import math
import time

import pytest
import rclpy
from builtin_interfaces.msg import Time
from lifecycle_msgs.msg import State, Transition
from lifecycle_msgs.srv import ChangeState
from rclpy.lifecycle import TransitionCallbackReturn
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Temperature

from sma_common import topics
from sma_interfaces.msg import MpcDiagnostics, TipDeflection, VoltageCommand, WirePower
from sma_mpc_controller.mpc_node import MpcNode
from sma_mpc_controller.solvers import SOLVERS
from sma_testing.graph import graph_fixture

DOMAIN_ID = 21  # this file's graph only
TIMEOUT_S = 60.0
PERIOD_S = 0.01  # the default scenario's (paper-simulation) sample time


graph = graph_fixture(DOMAIN_ID)


class Rig:
    """A stand-in for the plant: publishes measurements, records what the MPC sends back."""

    def __init__(self, context):
        self.node = rclpy.create_node("rig", context=context)
        qos, out = topics.SUBSCRIBER_QOS, topics.STREAM_QOS
        self.deflection = self.node.create_publisher(TipDeflection, topics.TIP_DEFLECTION, out)
        self.temperature = self.node.create_publisher(Temperature, topics.WIRE_TEMPERATURE, out)
        self.power = self.node.create_publisher(WirePower, topics.WIRE_POWER, out)
        self.commands: list[VoltageCommand] = []
        self.diagnostics: list[MpcDiagnostics] = []
        self.node.create_subscription(VoltageCommand, topics.VOLTAGE_COMMAND, self.commands.append, qos)
        self.node.create_subscription(MpcDiagnostics, topics.MPC_DIAGNOSTICS, self.diagnostics.append, qos)
        self._last_s = 0.0  # the stamp of the last sample

    def measure(self, executor, mpc, deflection=5e-3, temperature=50.0, power=0.0):
        """One sample of each sensor; the deflection, which triggers the tick, once the others are in.
        A period after the one before at the earliest, as a plant samples (the MPC ticks at most
        once per half period, and the silence timer only once the data is stale)."""
        time.sleep(max(self._last_s + PERIOD_S - time.time(), 0.0))
        stamp = self.node.get_clock().now().to_msg()
        self._last_s = stamp.sec + stamp.nanosec * 1e-9
        t = Temperature(temperature=temperature)
        p = WirePower(power=power, voltage=0.0, current=0.0)
        d = TipDeflection(deflection=deflection)
        for msg in (t, p, d):
            msg.header.stamp = stamp
        self.temperature.publish(t)
        self.power.publish(p)
        received = {"temperature", "power"}
        assert spin_until(executor, lambda: all(holds(mpc, name, stamp) for name in received))
        self.deflection.publish(d)
        return stamp


def holds(mpc, sensor, stamp):
    """Whether the MPC holds a reading of `sensor` stamped `stamp` or later."""
    reading = getattr(mpc._gate.measurements, sensor)
    return reading is not None and reading.stamp_s >= stamp.sec + stamp.nanosec * 1e-9  # as the node computes it


def spin_until(executor, condition, timeout=TIMEOUT_S):
    deadline = time.monotonic() + timeout
    while not condition() and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.05)
    return condition()


def connected(executor, rig, mpc):
    return spin_until(executor, lambda: rig.deflection.get_subscription_count() > 0
                      and mpc._command_pub.get_subscription_count() > 0)


def test_lifecycle_builds_the_qp_publishes_only_when_active_and_zero_on_deactivate(graph):
    context, executor, add = graph
    mpc = add(MpcNode(context=context))
    rig = Rig(context)
    add(rig.node)
    assert mpc._state_machine.current_state[1] == "unconfigured" and mpc.controller is None
    assert mpc.trigger_configure() == TransitionCallbackReturn.SUCCESS
    assert mpc.controller is not None and mpc.controller.qp.horizon == 10
    assert connected(executor, rig, mpc)

    rig.measure(executor, mpc)
    spin_until(executor, lambda: bool(rig.commands), timeout=1.0)
    assert rig.commands == []  # inactive: no command

    assert mpc.trigger_activate() == TransitionCallbackReturn.SUCCESS
    stamp = rig.measure(executor, mpc)
    assert spin_until(executor, lambda: rig.commands and rig.diagnostics)
    command, diagnostics = rig.commands[-1], rig.diagnostics[-1]
    assert command.header.stamp == stamp  # answers that measurement
    assert command.voltage == pytest.approx(8.0)  # the first inputs saturate
    assert diagnostics.status_name == "SOLVED" and diagnostics.solver_name == "daqp"
    assert len(diagnostics.predicted_deflection) == 10 and len(diagnostics.predicted_temperature) == 10
    assert diagnostics.header.stamp == stamp and not diagnostics.fallback_active

    count = len(rig.commands)
    assert mpc.trigger_deactivate() == TransitionCallbackReturn.SUCCESS
    assert spin_until(executor, lambda: len(rig.commands) > count)
    assert rig.commands[-1].voltage == 0.0
    assert mpc.trigger_cleanup() == TransitionCallbackReturn.SUCCESS
    assert mpc.controller is None
    assert mpc.trigger_shutdown() == TransitionCallbackReturn.SUCCESS
    assert mpc._state_machine.current_state[0] == State.PRIMARY_STATE_FINALIZED


def active_after_one_tick(graph):
    """An active MPC that has answered one measurement from the rig."""
    context, executor, add = graph
    mpc = add(MpcNode(context=context))
    rig = Rig(context)
    add(rig.node)
    mpc.trigger_configure()
    assert connected(executor, rig, mpc)
    mpc.trigger_activate()
    rig.measure(executor, mpc)
    assert spin_until(executor, lambda: rig.commands)
    return executor, mpc, rig


def test_shutdown_while_active_publishes_zero(graph):
    executor, mpc, rig = active_after_one_tick(graph)
    mpc.trigger_shutdown()
    assert spin_until(executor, lambda: rig.commands[-1].voltage == 0.0)


def test_silence_gives_zero_volts_after_the_stale_limit(graph):
    executor, _, rig = active_after_one_tick(graph)
    # No more measurements: the silence timer ticks, the data goes stale, the command goes to 0 V.
    assert spin_until(executor, lambda: rig.diagnostics and rig.diagnostics[-1].safety_action
                      == MpcDiagnostics.SAFETY_ZERO_STALE_DATA)
    assert rig.commands[-1].voltage == 0.0


def test_invalid_parameter_changes_are_rejected_with_a_reason_and_change_nothing(graph):
    context, _, add = graph
    mpc = add(MpcNode(context=context))
    mpc.trigger_configure()
    before = mpc.config
    cases = {
        Parameter("temperature_min_c", value=60.0): "temperature_min_c",  # above the upper limit
        Parameter("voltage_min_v", value=-200.0): "voltage_min_v",  # outside the declared range
        Parameter("horizon", value=0): "horizon",
        Parameter("solver", value="cplex"): "solver",
        Parameter("scenario", value="paper-experiment"): "scenario",  # read-only
    }
    for parameter, name in cases.items():
        result = mpc.set_parameters([parameter])[0]
        assert not result.successful, name
        assert result.reason
        if name in ("temperature_min_c", "solver"):
            assert name in result.reason
    assert mpc.config is before
    assert mpc.get_parameter("temperature_min_c").value == 50.0


def test_a_valid_change_rebuilds_the_qp(graph):
    context, _, add = graph
    mpc = add(MpcNode(context=context))
    mpc.trigger_configure()
    changes = [Parameter("horizon", value=5), Parameter("temperature_max_c", value=math.nan)]
    assert all(result.successful for result in mpc.set_parameters(changes))
    assert mpc.controller.qp.horizon == 5
    assert mpc.controller.design.thermal_limits.group_names == ("P upper", "P lower", "T lower")


def test_every_parameter_is_declared_with_a_description(graph):
    context, _, add = graph
    mpc = add(MpcNode(context=context))
    names = mpc._specs.keys()
    descriptors = mpc.describe_parameters(list(names))
    assert all(d.description for d in descriptors)
    read_only = {d.name for d in descriptors if d.read_only}
    assert read_only == {"scenario", "model_file", "sample_time_s", "ambient_temperature_c",
                         "hard_voltage_limit_v", "hard_cutoff_c", "hard_max_data_age_s"}
    horizon = next(d for d in descriptors if d.name == "horizon")
    assert (horizon.integer_range[0].from_value, horizon.integer_range[0].to_value) == (1, 200)


def test_a_scenario_parameter_file_sets_the_defaults(graph):
    context, _, add = graph
    mpc = add(MpcNode(context=context, parameter_overrides=[Parameter("scenario", value="paper-experiment")]))
    assert mpc.get_parameter("sample_time_s").value == 0.001
    assert mpc.get_parameter("voltage_max_v").value == 7.0
    assert math.isnan(mpc.get_parameter("temperature_max_c").value)


def change_state(executor, client, transition):
    """Ask the MPC's lifecycle service for a transition by id or label; its success."""
    request = ChangeState.Request()
    if isinstance(transition, str):
        request.transition.label = transition
    else:
        request.transition.id = transition
    future = client.call_async(request)
    assert spin_until(executor, future.done)
    return future.result().success


# From each state, transitions it does not offer (by id and by label).
INVALID_TRANSITIONS = {
    "unconfigured": [Transition.TRANSITION_ACTIVATE, Transition.TRANSITION_DEACTIVATE, Transition.TRANSITION_CLEANUP,
                     "activate", "no_such_transition"],
    "inactive": [Transition.TRANSITION_CONFIGURE, Transition.TRANSITION_DEACTIVATE, "configure"],
    "active": [Transition.TRANSITION_CONFIGURE, Transition.TRANSITION_ACTIVATE, Transition.TRANSITION_CLEANUP],
}


def test_an_invalid_lifecycle_transition_is_refused_and_the_node_stays_in_its_state(graph):
    """rclpy 7.1.6 raised from the service callback, which killed the MPC process."""
    context, executor, add = graph
    mpc = add(MpcNode(context=context))
    caller = add(rclpy.create_node("caller", context=context))
    client = caller.create_client(ChangeState, "/mpc_node/change_state")
    assert client.wait_for_service(timeout_sec=TIMEOUT_S)
    for state, bring_up in (("unconfigured", None), ("inactive", Transition.TRANSITION_CONFIGURE),
                            ("active", Transition.TRANSITION_ACTIVATE)):
        if bring_up is not None:
            assert change_state(executor, client, bring_up)
        for transition in INVALID_TRANSITIONS[state]:
            assert not change_state(executor, client, transition), (state, transition)
            assert mpc._state_machine.current_state[1] == state
    assert change_state(executor, client, "deactivate") and change_state(executor, client, "cleanup")
    assert not mpc.finished
    assert change_state(executor, client, "shutdown")
    assert mpc.finished  # a finalized node ends its process (node_main stops spinning)


def test_no_live_parameter_change_exceeds_the_hard_ceilings(graph):
    context, _, add = graph
    mpc = add(MpcNode(context=context))
    mpc.trigger_configure()
    for parameter in (Parameter("voltage_max_v", value=100.0), Parameter("over_temperature_cutoff_c", value=math.inf),
                      Parameter("stale_after_ticks", value=1000), Parameter("hard_voltage_limit_v", value=100.0)):
        result = mpc.set_parameters([parameter])[0]
        assert not result.successful and result.reason, parameter.name
    assert mpc.set_parameters([Parameter("temperature_max_c", value=math.nan)])[0].successful
    assert mpc.controller.safety.limits.cutoff_c == 60.0  # not the 80 degC of "no upper limit"
    assert mpc.set_parameters([Parameter("voltage_max_v", value=4.0)])[0].successful  # tighter is fine
    assert mpc.controller.safety.limits.voltage_max_v == 4.0


def test_a_change_whose_controller_fails_to_build_is_refused_and_changes_nothing(graph, monkeypatch):
    context, _, add = graph
    mpc = add(MpcNode(context=context))
    mpc.trigger_configure()
    before = (mpc.config, mpc.controller, mpc.controller.qp, mpc.controller.solver)

    def failing_setup(qp):
        raise RuntimeError("OSQP setup failed")

    monkeypatch.setitem(SOLVERS, "osqp", failing_setup)
    result = mpc.set_parameters_atomically([Parameter("solver", value="osqp"), Parameter("horizon", value=5)])
    assert not result.successful and "OSQP setup failed" in result.reason
    assert (mpc.config, mpc.controller, mpc.controller.qp, mpc.controller.solver) == before
    assert mpc.get_parameter("horizon").value == 10


def test_a_future_stamped_sample_is_refused_and_later_samples_still_tick(graph):
    executor, mpc, rig = active_after_one_tick(graph)
    year_2036 = Time(sec=2_100_000_000)
    for publisher, msg in ((rig.temperature, Temperature(temperature=50.0)), (rig.power, WirePower(power=0.0)),
                           (rig.deflection, TipDeflection(deflection=5e-3))):
        msg.header.stamp = year_2036
        publisher.publish(msg)
    assert spin_until(executor, lambda: mpc._gate.rejected_stamps >= 3)
    count = len(rig.commands)
    stamp = rig.measure(executor, mpc)
    assert spin_until(executor, lambda: len(rig.commands) > count and rig.commands[-1].header.stamp == stamp
                      and rig.diagnostics[-1].header.stamp == stamp)
    assert rig.diagnostics[-1].rejected_bad_stamp >= 3 and rig.diagnostics[-1].status_name == "SOLVED"


def test_malformed_sensor_bytes_are_counted_and_dropped_and_the_node_keeps_ticking(graph):
    executor, mpc, rig = active_after_one_tick(graph)
    good = serialize_message(TipDeflection(deflection=5e-3))
    garbage = [b"", b"garbage", good[:-1], b"\x00\x07" + good[2:], b"\x00\x01\x00\x00" + b"\xff" * 40]
    for data in garbage:
        rig.deflection.publish(data)
        rig.temperature.publish(data)
    assert spin_until(executor, lambda: mpc._malformed() >= 2 * len(garbage)), mpc._malformed()
    count = len(rig.commands)
    stamp = rig.measure(executor, mpc)
    assert spin_until(executor, lambda: len(rig.commands) > count and rig.diagnostics[-1].header.stamp == stamp)
    assert rig.diagnostics[-1].status_name == "SOLVED" and rig.diagnostics[-1].rejected_malformed == mpc._malformed()


def test_a_second_sensor_publisher_gives_zero_volts_until_it_leaves(graph):
    """A rogue publisher of wire_temperature (50 degC, while the wire may be hotter): its readings
    cannot be told from the sensor's, so nothing is obeyed while both are matched (rule 0)."""
    executor, mpc, rig = active_after_one_tick(graph)
    context = rig.node.context
    rogue = rclpy.create_node("rogue_thermometer", context=context)
    executor.add_node(rogue)
    rogue.create_publisher(Temperature, topics.WIRE_TEMPERATURE, topics.STREAM_QOS)
    assert spin_until(executor, lambda: mpc.controller.safety.several_sources)
    stamp = rig.measure(executor, mpc)
    assert spin_until(executor, lambda: rig.diagnostics and rig.diagnostics[-1].header.stamp == stamp)
    diagnostics = rig.diagnostics[-1]
    assert diagnostics.safety_action == MpcDiagnostics.SAFETY_ZERO_SEVERAL_SOURCES
    # (the silence timer's ticks meanwhile count too)
    assert diagnostics.several_sources_ticks >= 1 and rig.commands[-1].voltage == 0.0
    names = mpc._measurement_subscriptions["temperature"].sources.names(topics.WIRE_TEMPERATURE)
    assert names == ["/rig", "/rogue_thermometer"]

    executor.remove_node(rogue)
    rogue.destroy_node()
    assert spin_until(executor, lambda: not mpc.controller.safety.several_sources)
    stamp = rig.measure(executor, mpc)
    assert spin_until(executor, lambda: rig.diagnostics[-1].header.stamp == stamp)
    assert rig.diagnostics[-1].status_name == "SOLVED" and rig.commands[-1].voltage != 0.0


@pytest.mark.parametrize("lockstep", [False, True])
def test_a_best_effort_sensor_publisher_is_met_and_commands_are_never_replayed_to_late_joiners(graph, lockstep):
    """REP-2003 sensor data (best effort) on wire_temperature is accepted; voltage_command is volatile.
    In real time every sensor subscription is best effort from the start; in lockstep they are
    reliable, and the one that meets a best-effort publisher turns best effort."""
    context, executor, add = graph
    mpc = add(MpcNode(context=context, parameter_overrides=[Parameter("use_sim_time", value=lockstep)]))
    rig = Rig(context)
    rig.node.destroy_publisher(rig.temperature)
    rig.temperature = rig.node.create_publisher(Temperature, topics.WIRE_TEMPERATURE, topics.SENSOR_DATA_QOS)
    clock = rig.node.create_publisher(Clock, topics.CLOCK, topics.STREAM_QOS)
    add(rig.node)
    assert mpc.trigger_configure() == TransitionCallbackReturn.SUCCESS
    assert mpc.trigger_activate() == TransitionCallbackReturn.SUCCESS
    temperature = mpc._measurement_subscriptions["temperature"]
    assert spin_until(executor, lambda: temperature.best_effort and rig.temperature.get_subscription_count() > 0)
    # The replaced publisher is gone from the graph (until then two sources: 0 V, rule 0).
    assert spin_until(executor, lambda: not mpc.controller.safety.several_sources)
    # reliable publishers, lockstep: reliable
    assert mpc._measurement_subscriptions["deflection"].best_effort is not lockstep
    assert connected(executor, rig, mpc)
    if lockstep:  # the simulator's clock stands at the sample's time
        now = rig.node.get_clock().now()
        clock.publish(Clock(clock=now.to_msg()))
        assert spin_until(executor, lambda: mpc.get_clock().now() >= now)
    stamp = rig.measure(executor, mpc)
    assert spin_until(executor, lambda: rig.diagnostics and rig.diagnostics[-1].header.stamp == stamp)
    assert rig.commands[-1].voltage == pytest.approx(8.0) and rig.diagnostics[-1].status_name == "SOLVED"

    assert mpc.trigger_deactivate() == TransitionCallbackReturn.SUCCESS  # 0 V, and nothing after it
    assert spin_until(executor, lambda: rig.commands[-1].voltage == 0.0)
    late = rclpy.create_node("late_amplifier", context=context)
    add(late)
    replayed: list[VoltageCommand] = []
    for durability in (DurabilityPolicy.TRANSIENT_LOCAL, DurabilityPolicy.VOLATILE):
        qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE, durability=durability)
        late.create_subscription(VoltageCommand, topics.VOLTAGE_COMMAND, replayed.append, qos)
    assert spin_until(executor, lambda: mpc._command_pub.get_subscription_count() >= 2)
    spin_until(executor, lambda: bool(replayed), timeout=1.0)
    assert replayed == []  # neither the 8 V nor the 0 V sent before it joined

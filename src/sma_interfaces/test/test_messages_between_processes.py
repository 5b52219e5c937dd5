"""Every sma_interfaces message survives a trip through rclpy and DDS between two processes."""

import math
import os
import subprocess
import sys
import time

import pytest

# Its own domain, so this graph never meets another test's.
DOMAIN_ID = "11"

PUBLISHER = r'''
import sys, time
import rclpy
from builtin_interfaces.msg import Time
from sma_interfaces.msg import MpcDiagnostics, TipDeflection, VoltageCommand, WirePower

rclpy.init()
node = rclpy.create_node("message_source")
stamp = Time(sec=12, nanosec=345)
tip = TipDeflection(deflection=-0.00512)
tip.header.stamp = stamp
tip.header.frame_id = "laser"
power = WirePower(power=0.75, voltage=2.5, current=0.3)
power.header.stamp = stamp
command = VoltageCommand(voltage=-7.25)
command.header.stamp = stamp
diag = MpcDiagnostics(
    status=MpcDiagnostics.STATUS_MAX_ITERATIONS, status_name="MAX_ITERATIONS", solver_name="daqp",
    iterations=17, solve_time=2.1e-5, tick_time=3.4e-5, objective=-1.5, slack_temperature=0.25,
    slack_power=0.0, planned_voltage=float("nan"), voltage=0.0,
    safety_action=MpcDiagnostics.SAFETY_SHIFTED_PLAN, fallback_active=True,
    predicted_deflection=[0.001, 0.002], predicted_temperature=[50.5, 51.0, 51.5],
    predicted_power=[0.9], deadline_misses=3)
diag.header.stamp = stamp
messages = [(TipDeflection, tip), (WirePower, power), (VoltageCommand, command), (MpcDiagnostics, diag)]
publishers = [(node.create_publisher(kind, kind.__name__, 10), msg) for kind, msg in messages]
print("ready", flush=True)
while rclpy.ok():
    for publisher, msg in publishers:
        publisher.publish(msg)
    time.sleep(0.05)
'''


@pytest.fixture
def ros_env(monkeypatch: pytest.MonkeyPatch) -> dict[str, str]:
    monkeypatch.setenv("ROS_DOMAIN_ID", DOMAIN_ID)
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE",
                       os.environ.get("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST"))
    return dict(os.environ)


def test_every_message_arrives_intact_from_another_process(ros_env: dict[str, str]) -> None:
    import rclpy

    from sma_interfaces.msg import MpcDiagnostics, TipDeflection, VoltageCommand, WirePower
    from sma_testing.graph import ros_graph

    source = subprocess.Popen([sys.executable, "-c", PUBLISHER], env=ros_env, stdout=subprocess.PIPE,
                              text=True)
    received: dict[str, object] = {}
    with ros_graph(int(DOMAIN_ID)) as (context, executor, add):
        try:
            node = rclpy.create_node("message_sink", context=context)
            for kind in (TipDeflection, WirePower, VoltageCommand, MpcDiagnostics):
                node.create_subscription(kind, kind.__name__,
                                         lambda msg, name=kind.__name__: received.setdefault(name, msg), 10)
            add(node)
            deadline = time.monotonic() + 120.0
            while len(received) < 4 and time.monotonic() < deadline and source.poll() is None:
                executor.spin_once(timeout_sec=0.1)
        finally:
            source.terminate()
            source.wait(timeout=30)

    assert sorted(received) == ["MpcDiagnostics", "TipDeflection", "VoltageCommand", "WirePower"]
    tip = received["TipDeflection"]
    assert tip.deflection == -0.00512
    assert (tip.header.stamp.sec, tip.header.stamp.nanosec, tip.header.frame_id) == (12, 345, "laser")
    power = received["WirePower"]
    assert (power.power, power.voltage, power.current) == (0.75, 2.5, 0.3)
    assert received["VoltageCommand"].voltage == -7.25
    assert received["VoltageCommand"].header.stamp.sec == 12
    diag = received["MpcDiagnostics"]
    assert diag.status == MpcDiagnostics.STATUS_MAX_ITERATIONS and diag.status_name == "MAX_ITERATIONS"
    assert (diag.solver_name, diag.iterations, diag.deadline_misses) == ("daqp", 17, 3)
    assert (diag.solve_time, diag.tick_time, diag.objective) == (2.1e-5, 3.4e-5, -1.5)
    assert (diag.slack_temperature, diag.slack_power, diag.voltage) == (0.25, 0.0, 0.0)
    assert math.isnan(diag.planned_voltage)
    assert diag.safety_action == MpcDiagnostics.SAFETY_SHIFTED_PLAN and diag.fallback_active
    assert list(diag.predicted_deflection) == [0.001, 0.002]
    assert list(diag.predicted_temperature) == [50.5, 51.0, 51.5]
    assert list(diag.predicted_power) == [0.9]

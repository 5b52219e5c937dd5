"""`bridge_mpc`'s nodes in-process with real rclpy and the virtual rig over a real UDP socket: the
bridge hands each sample to the MPC, the MPC each command to the shield, by direct call; every
message is still published, and the MPC's last word at the device is 0 V."""

import threading
import time
from pathlib import Path

import rclpy
from ament_index_python.packages import get_package_share_directory
from rclpy.experimental import EventsExecutor
from rclpy.lifecycle import TransitionCallbackReturn
from rclpy.parameter import Parameter

from sma_bringup.composition import connect
from sma_common import topics
from sma_common.sensors import SENSOR_TOPICS
from sma_hardware_bridge.calibration import load_calibration, with_new_key
from sma_hardware_bridge.devices.udp import free_udp_port
from sma_hardware_bridge.hardware_bridge_node import HardwareBridgeNode
from sma_hardware_bridge.virtual_rig import UdpLink, VirtualRig
from sma_interfaces.msg import TipDeflection, VoltageCommand
from sma_mpc_controller.mpc_node import MpcNode
from sma_testing.graph import ros_graph

DOMAIN_ID = 27  # this file's graph only
TIMEOUT_S = 60.0
SCENARIO = "paper-simulation"  # Ts = 10 ms: a loaded machine still answers within the shield's 3 periods
DRIVE_S = 2.0


def test_the_composed_bridge_and_mpc_close_the_loop_through_the_rig_by_direct_calls(tmp_path):
    calibration = with_new_key(Path(get_package_share_directory("sma_hardware_bridge")) / "config"
                               / "virtual_rig.yaml", tmp_path)
    rig_port, bridge_port = free_udp_port(), free_udp_port()
    rig = VirtualRig(SCENARIO, None, load_calibration(str(calibration)),
                     UdpLink(("127.0.0.1", rig_port), ("127.0.0.1", bridge_port)))
    with ros_graph(DOMAIN_ID, EventsExecutor) as (context, executor, add):
        bridge = HardwareBridgeNode(context=context, parameter_overrides=[
            Parameter("calibration_file", value=str(calibration)), Parameter("sample_time_s", value=0.01),
            Parameter("device", value="udp"), Parameter("udp_rig_host", value="127.0.0.1"),
            Parameter("udp_rig_port", value=rig_port), Parameter("udp_local_host", value="127.0.0.1"),
            Parameter("udp_local_port", value=bridge_port)])
        mpc = MpcNode(context=context, parameter_overrides=[Parameter("scenario", value=SCENARIO)])
        listener = rclpy.create_node("listener", context=context)
        samples: list[TipDeflection] = []
        commands: list[VoltageCommand] = []
        listener.create_subscription(TipDeflection, topics.TIP_DEFLECTION, samples.append, topics.RECORDER_QOS)
        listener.create_subscription(VoltageCommand, topics.VOLTAGE_COMMAND, commands.append, topics.RECORDER_QOS)
        nodes = [bridge, mpc, listener]
        stop = [False]
        rig_thread = threading.Thread(target=lambda: rig.run(0.0, stop), name="virtual-rig")

        def spin_until(condition, what):
            deadline = time.monotonic() + TIMEOUT_S
            while not condition():
                assert time.monotonic() < deadline, what
                executor.spin_once(timeout_sec=0.05)

        for node in nodes:
            add(node)
        try:
            connect([bridge, mpc])
            for node in (mpc, bridge):
                assert node.trigger_configure() == TransitionCallbackReturn.SUCCESS, node.get_name()
                assert node.trigger_activate() == TransitionCallbackReturn.SUCCESS, node.get_name()
            spin_until(lambda: bridge._sensors.publishers["deflection"].get_subscription_count() > 0
                       and mpc._command_pub.get_subscription_count() > 0, "the listener matched")
            rig_thread.start()
            spin_until(lambda: len(rig.applied) >= DRIVE_S / 0.01, "the MPC's commands at the device")

            # No subscription carried the loop: the MPC subscribes to no sensor, the bridge to no command.
            assert not {s.topic_name for s in mpc.subscriptions} & {f"/{t}" for t in SENSOR_TOPICS}
            assert f"/{topics.VOLTAGE_COMMAND}" not in {s.topic_name for s in bridge.subscriptions}
            # Yet the MPC answered the rig's samples and drove the wire, and its commands were published
            # too: each that drives (not a watchdog's 0 V, stamped with its own time) stamped with a
            # sample the listener heard.
            answered = [latency for *_frame, latency in rig.applied if latency is not None]
            assert len(answered) >= DRIVE_S / 0.01 / 2
            assert any(output_v != 0.0 for _sequence, _answers, output_v, *_arrival in rig.applied)
            spin_until(lambda: len(commands) >= DRIVE_S / 0.01, "the published commands")
            heard = {(s.header.stamp.sec, s.header.stamp.nanosec) for s in samples}
            driving = {(c.header.stamp.sec, c.header.stamp.nanosec) for c in commands[:100] if c.voltage != 0.0}
            assert driving and driving <= heard

            # The MPC's deactivation reaches the device as 0 V, and nothing drives after it: the
            # bridge writes the shield's 0 V again on every sample.
            mpc.trigger_deactivate()
            written = len(rig.applied)
            spin_until(lambda: len(rig.applied) > written + 10, "the bridge's writes after the deactivation")
            assert rig.output_v == 0.0
            assert all(output_v == 0.0 for _sequence, _answers, output_v, *_arrival in rig.applied[-10:])
        finally:
            stop[0] = True
            if rig_thread.is_alive():
                rig_thread.join(timeout=TIMEOUT_S)

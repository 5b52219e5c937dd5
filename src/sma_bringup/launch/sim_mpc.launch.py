"""One simulated beam: the MPC, the simulator and the recorder, for users with a full ROS 2 Jazzy.

    ros2 launch sma_bringup sim_mpc.launch.py scenario:=paper-simulation
    ros2 launch sma_bringup sim_mpc.launch.py namespace:=beam2 lockstep:=false bag:=runs/beam2

The MPC is configured and activated once by lifecycle events (a later `ros2 lifecycle set` is
left alone); the simulator is started when the MPC first becomes active, and the launch ends
when the simulator's run is done (keep_alive:=true keeps the MPC and recorder up).

Several beams on one graph: each in its own namespace, by `namespace:=` or by including this file
under a `PushRosNamespace` (Python, XML or YAML: see two_beams.launch.*). Each beam's lockstep
clock is its own, `/<namespace>/clock` (its simulator and MPC are remapped to it), so two lockstep
beams never tick on each other's time. The bag defaults to a new directory
runs/launch-TIME[-NAMESPACE].
"""

import os
import signal
import time
from typing import Any

from launch import LaunchContext, LaunchDescription
from launch.actions import (
    DeclareLaunchArgument,
    EmitEvent,
    OpaqueFunction,
    RegisterEventHandler,
    SetEnvironmentVariable,
)
from launch.conditions import IfCondition, UnlessCondition
from launch.event_handlers import OnProcessExit
from launch.events import matches_action
from launch.events.process import SignalProcess
from launch.substitutions import PathJoinSubstitution
from launch_ros.actions import LifecycleNode, Node
from launch_ros.event_handlers import OnStateTransition
from launch_ros.events.lifecycle import ChangeState
from launch_ros.substitutions import FindPackageShare
from lifecycle_msgs.msg import Transition

from sma_bringup.launching import argument, effective_namespace, flag
from sma_common import topics
from sma_common.sensors import SENSOR_TOPICS


def _beam(context: LaunchContext) -> list:
    # Everything is resolved here, now: the simulator starts later, from an event handler, when an
    # including group's launch configurations and pushed namespace are gone.
    namespace = effective_namespace(context)
    scenario, mpc_params, sim_params = (argument(context, name) for name in ("scenario", "mpc_params", "sim_params"))
    lockstep, record = flag(context, "lockstep"), flag(context, "record")
    suffix = namespace.strip("/").replace("/", "-")
    bag = argument(context, "bag") or os.path.join(
        "runs", "launch-" + time.strftime("%Y%m%d-%H%M%S") + (f"-{suffix}" if suffix else ""))
    clock = [("/clock", f"{namespace}/clock")] if namespace != "/" else []

    recorded = [*SENSOR_TOPICS, topics.SHIELD_STATUS, topics.VOLTAGE_COMMAND, topics.MPC_DIAGNOSTICS,
                topics.MPC_SETTINGS, *([topics.CLOCK] if lockstep else [])]
    mpc = LifecycleNode(
        package="sma_mpc_controller", executable="mpc_node", name="mpc_node", namespace=namespace,
        parameters=[mpc_params, {"scenario": scenario, "use_sim_time": lockstep}],
        remappings=clock, output="screen")
    sim = Node(
        package="sma_plant_sim", executable="plant_sim_node", name="plant_sim", namespace=namespace,
        parameters=[sim_params,
                    {"scenario": scenario, "lockstep": lockstep, "autostart": True,
                     "expected_subscribers": 2 if record else 1}],  # the MPC, and the recorder
        remappings=clock, output="screen")
    recorder = Node(
        package="sma_recording", executable="recorder", name="recorder", namespace=namespace,
        # The plant's topics last: the simulator, waiting for its two subscribers, then starts only
        # once the recorder hears the MPC too (else its first commands can go unrecorded).
        arguments=[os.path.join(bag, "closed_loop"), "--scenario", scenario, "--run", "closed_loop",
                   "--plant-topics-last", *[a for topic in recorded for a in ("--topic", topic)]],
        remappings=clock, condition=IfCondition(str(record)), output="screen")

    def end_with_the_run(_event: Any, launch_context: LaunchContext) -> list[EmitEvent]:
        """This beam's MPC and recorder stopped as on Ctrl-C (0 V, bag finalised), not the whole
        launch: a beam included beside others ends alone, and the launch ends with the last one.
        Nothing when the launch is shutting down already (Ctrl-C stopped the simulator too)."""
        if launch_context.is_shutdown:
            return []
        return [EmitEvent(event=SignalProcess(signal_number=signal.SIGINT, process_matcher=matches_action(node)))
                for node in (mpc, *([recorder] if record else []))]

    def transition(transition_id: int) -> EmitEvent:
        return EmitEvent(event=ChangeState(lifecycle_node_matcher=matches_action(mpc), transition_id=transition_id))

    return [
        # Once each: a manual deactivate/activate later must not re-trigger them.
        RegisterEventHandler(OnStateTransition(target_lifecycle_node=mpc, goal_state="inactive", handle_once=True,
                                               entities=[transition(Transition.TRANSITION_ACTIVATE)])),
        RegisterEventHandler(OnStateTransition(target_lifecycle_node=mpc, goal_state="active", handle_once=True,
                                               entities=[sim])),
        RegisterEventHandler(OnProcessExit(target_action=sim, on_exit=end_with_the_run),
                             condition=UnlessCondition(str(flag(context, "keep_alive")))),
        recorder,
        mpc,
        transition(Transition.TRANSITION_CONFIGURE),
    ]


def generate_launch_description() -> LaunchDescription:
    mpc_params = PathJoinSubstitution([FindPackageShare("sma_mpc_controller"), "config", "mpc_node.yaml"])
    sim_params = PathJoinSubstitution([FindPackageShare("sma_plant_sim"), "config", "plant_sim.yaml"])
    return LaunchDescription([
        # DDS stays on this machine unless the user chose a discovery range.
        SetEnvironmentVariable("ROS_AUTOMATIC_DISCOVERY_RANGE",
                               os.environ.get("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")),
        DeclareLaunchArgument("namespace", default_value="", description="namespace of this beam's nodes"),
        DeclareLaunchArgument("scenario", default_value="paper-simulation",
                              description="shipped scenario name or scenario YAML file"),
        DeclareLaunchArgument("mpc_params", default_value=mpc_params, description="mpc_node parameter file"),
        DeclareLaunchArgument("sim_params", default_value=sim_params, description="plant_sim parameter file"),
        DeclareLaunchArgument("lockstep", default_value="true",
                              description="lockstep on the beam's own clock (true) or real time (false)"),
        DeclareLaunchArgument("record", default_value="true", description="record the run to an MCAP bag"),
        DeclareLaunchArgument("bag", default_value="",
                              description="run directory for the bag; empty: a new runs/launch-TIME[-NAMESPACE]"),
        DeclareLaunchArgument("keep_alive", default_value="false",
                              description="keep the MPC and recorder up when the simulated run is done"),
        OpaqueFunction(function=_beam),
    ])

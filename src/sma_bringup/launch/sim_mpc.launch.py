"""The simulated beam, the MPC and the recorder, for users with a full ROS 2 Jazzy install.

    ros2 launch sma_bringup sim_mpc.launch.py scenario:=paper-simulation record:=true bag:=runs/my-run

The MPC node is configured and activated by lifecycle events; once it is active, the simulator
is started with its ~/start service. In lockstep (the default) everything runs on /clock.
Topic names are relative: a namespace (launch argument `namespace`) puts several beams on a graph.
"""

import os

from launch import LaunchDescription
from launch.actions import (
    DeclareLaunchArgument,
    EmitEvent,
    ExecuteProcess,
    RegisterEventHandler,
    SetEnvironmentVariable,
)
from launch.conditions import IfCondition
from launch.events import matches_action
from launch.substitutions import LaunchConfiguration, PathJoinSubstitution
from launch_ros.actions import LifecycleNode, Node, PushRosNamespace
from launch_ros.event_handlers import OnStateTransition
from launch_ros.events.lifecycle import ChangeState
from launch_ros.substitutions import FindPackageShare
from lifecycle_msgs.msg import Transition


def generate_launch_description() -> LaunchDescription:
    scenario = LaunchConfiguration("scenario")
    lockstep = LaunchConfiguration("lockstep")
    namespace = LaunchConfiguration("namespace")
    mpc_params = PathJoinSubstitution([FindPackageShare("sma_mpc_controller"), "config", "mpc_node.yaml"])
    sim_params = PathJoinSubstitution([FindPackageShare("sma_plant_sim"), "config", "plant_sim.yaml"])

    mpc = LifecycleNode(
        package="sma_mpc_controller", executable="mpc_node", name="mpc_node", namespace=namespace,
        parameters=[mpc_params, {"scenario": scenario, "use_sim_time": lockstep}], output="screen")
    sim = Node(
        package="sma_plant_sim", executable="plant_sim_node", name="plant_sim", namespace=namespace,
        parameters=[sim_params, {"scenario": scenario, "lockstep": lockstep}], output="screen")
    recorder = Node(
        package="sma_bringup", executable="recorder", name="recorder", namespace=namespace,
        arguments=[LaunchConfiguration("bag"), "--scenario", scenario, "--run", "closed_loop"],
        condition=IfCondition(LaunchConfiguration("record")), output="screen")
    configure = EmitEvent(event=ChangeState(lifecycle_node_matcher=matches_action(mpc),
                                            transition_id=Transition.TRANSITION_CONFIGURE))
    activate_when_configured = RegisterEventHandler(OnStateTransition(
        target_lifecycle_node=mpc, goal_state="inactive",
        entities=[EmitEvent(event=ChangeState(lifecycle_node_matcher=matches_action(mpc),
                                              transition_id=Transition.TRANSITION_ACTIVATE))]))
    start_sim_when_active = RegisterEventHandler(OnStateTransition(
        target_lifecycle_node=mpc, goal_state="active",
        entities=[ExecuteProcess(cmd=["ros2", "service", "call", "plant_sim/start", "std_srvs/srv/Trigger"],
                                 output="screen")]))

    return LaunchDescription([
        # DDS stays on this machine unless the user chose a discovery range.
        SetEnvironmentVariable("ROS_AUTOMATIC_DISCOVERY_RANGE",
                               os.environ.get("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")),
        DeclareLaunchArgument("scenario", default_value="paper-simulation",
                              description="shipped scenario name or scenario YAML file"),
        DeclareLaunchArgument("lockstep", default_value="true",
                              description="lockstep on /clock (true) or real time (false)"),
        DeclareLaunchArgument("record", default_value="true", description="record the run to an MCAP bag"),
        DeclareLaunchArgument("bag", default_value="runs/launch/closed_loop", description="bag directory"),
        DeclareLaunchArgument("namespace", default_value="", description="namespace of this beam's nodes"),
        PushRosNamespace(namespace),
        activate_when_configured,
        start_sim_when_active,
        recorder,
        sim,
        mpc,
        configure,
    ])

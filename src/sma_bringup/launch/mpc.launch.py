"""The MPC node alone, for a real rig (next to a hardware bridge) or another simulator.

    ros2 launch sma_bringup mpc.launch.py scenario:=paper-experiment                 # configured and activated
    ros2 launch sma_bringup mpc.launch.py namespace:=beam2 autostart:=false          # left unconfigured
    ros2 lifecycle set /beam2/mpc_node configure && ros2 lifecycle set /beam2/mpc_node activate

Arguments: namespace, scenario, mpc_params (parameter file, keyed /** so it applies in any
namespace), use_sim_time (false: a rig's wall clock), autostart (configure and activate once by
lifecycle events; later manual transitions are left alone). Included under a PushRosNamespace, the
node goes into the pushed namespace (under `namespace`, if given).
"""

import os

from launch import LaunchContext, LaunchDescription
from launch.actions import (
    DeclareLaunchArgument,
    EmitEvent,
    OpaqueFunction,
    RegisterEventHandler,
    SetEnvironmentVariable,
)
from launch.events import matches_action
from launch.substitutions import PathJoinSubstitution
from launch_ros.actions import LifecycleNode
from launch_ros.event_handlers import OnStateTransition
from launch_ros.events.lifecycle import ChangeState
from launch_ros.substitutions import FindPackageShare
from lifecycle_msgs.msg import Transition

from sma_bringup.launching import argument, effective_namespace, flag


def _mpc(context: LaunchContext) -> list:
    # Resolved now, so that it works included under a PushRosNamespace (sma_bringup.launching).
    mpc = LifecycleNode(package="sma_mpc_controller", executable="mpc_node", name="mpc_node",
                        namespace=effective_namespace(context),
                        parameters=[argument(context, "mpc_params"),
                                    {"scenario": argument(context, "scenario"),
                                     "use_sim_time": flag(context, "use_sim_time")}], output="screen")
    if not flag(context, "autostart"):
        return [mpc]

    def transition(transition_id: int) -> EmitEvent:
        return EmitEvent(event=ChangeState(lifecycle_node_matcher=matches_action(mpc), transition_id=transition_id))

    return [
        # Once: a manual deactivate/activate later must not re-trigger it.
        RegisterEventHandler(OnStateTransition(target_lifecycle_node=mpc, goal_state="inactive", handle_once=True,
                                               entities=[transition(Transition.TRANSITION_ACTIVATE)])),
        mpc,
        transition(Transition.TRANSITION_CONFIGURE),
    ]


def generate_launch_description() -> LaunchDescription:
    params = PathJoinSubstitution([FindPackageShare("sma_mpc_controller"), "config", "mpc_node.yaml"])
    return LaunchDescription([
        # DDS stays on this machine unless the user chose a discovery range.
        SetEnvironmentVariable("ROS_AUTOMATIC_DISCOVERY_RANGE",
                               os.environ.get("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")),
        DeclareLaunchArgument("namespace", default_value="", description="namespace of this beam's nodes"),
        DeclareLaunchArgument("scenario", default_value="paper-experiment",
                              description="shipped scenario name or scenario YAML file"),
        DeclareLaunchArgument("mpc_params", default_value=params, description="mpc_node parameter file"),
        DeclareLaunchArgument("use_sim_time", default_value="false",
                              description="tick on /clock (a simulator's) instead of the wall clock"),
        DeclareLaunchArgument("autostart", default_value="true",
                              description="configure and activate the MPC once it is up"),
        OpaqueFunction(function=_mpc),
    ])

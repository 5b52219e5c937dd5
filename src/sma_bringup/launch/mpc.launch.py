"""The MPC node alone, for a real rig (next to a hardware bridge) or another simulator.

    ros2 launch sma_bringup mpc.launch.py scenario:=paper-experiment
    ros2 lifecycle set /mpc_node configure && ros2 lifecycle set /mpc_node activate
"""

import os

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, SetEnvironmentVariable
from launch.substitutions import LaunchConfiguration, PathJoinSubstitution
from launch_ros.actions import LifecycleNode
from launch_ros.substitutions import FindPackageShare


def generate_launch_description() -> LaunchDescription:
    params = PathJoinSubstitution([FindPackageShare("sma_mpc_controller"), "config", "mpc_node.yaml"])
    return LaunchDescription([
        SetEnvironmentVariable("ROS_AUTOMATIC_DISCOVERY_RANGE",
                               os.environ.get("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")),
        DeclareLaunchArgument("scenario", default_value="paper-experiment",
                              description="shipped scenario name or scenario YAML file"),
        DeclareLaunchArgument("namespace", default_value="", description="namespace of this beam's nodes"),
        LifecycleNode(package="sma_mpc_controller", executable="mpc_node", name="mpc_node",
                      namespace=LaunchConfiguration("namespace"),
                      parameters=[params, {"scenario": LaunchConfiguration("scenario")}], output="screen"),
    ])

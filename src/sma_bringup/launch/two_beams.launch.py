"""Two simulated beams side by side, each sim_mpc.launch.py included under its own namespace, as a
bigger robot's bringup includes it:

    ros2 launch sma_bringup two_beams.launch.py scenario:=paper-simulation bag_root:=runs/two

Each beam runs on its own lockstep clock (/beam1/clock, /beam2/clock), records into
BAG_ROOT/<beam>, and ends with its run; the launch ends when both have.
"""

import os

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, GroupAction, IncludeLaunchDescription
from launch.launch_description_sources import PythonLaunchDescriptionSource
from launch.substitutions import LaunchConfiguration, PathJoinSubstitution
from launch_ros.actions import PushRosNamespace
from launch_ros.substitutions import FindPackageShare

BEAMS = ("beam1", "beam2")


def generate_launch_description() -> LaunchDescription:
    beam = PathJoinSubstitution([FindPackageShare("sma_bringup"), "launch", "sim_mpc.launch.py"])
    return LaunchDescription([
        DeclareLaunchArgument("scenario", default_value="paper-simulation", description="every beam's scenario"),
        DeclareLaunchArgument("bag_root", default_value=os.path.join("runs", "two_beams"),
                              description="each beam's bag goes into BAG_ROOT/<beam>"),
        *[GroupAction([
            PushRosNamespace(name),
            IncludeLaunchDescription(PythonLaunchDescriptionSource(beam), launch_arguments={
                "scenario": LaunchConfiguration("scenario"),
                "bag": PathJoinSubstitution([LaunchConfiguration("bag_root"), name])}.items()),
        ]) for name in BEAMS],
    ])

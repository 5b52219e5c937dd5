"""launch_testing, as `colcon test` runs launch tests where launch is installed: sim_mpc.launch.py
brings the closed loop up, it runs the whole scenario and ends; every process exits cleanly and
the bag holds every sample and ends with the MPC's 0 V. Skipped where launch_testing is absent."""

import tempfile
import unittest
from pathlib import Path

import pytest

pytest.importorskip("launch_testing", reason="launch_testing is not installed here")

import launch_testing
import launch_testing.actions
import launch_testing.asserts
from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import IncludeLaunchDescription, SetEnvironmentVariable
from launch.launch_description_sources import PythonLaunchDescriptionSource

from sma_recording.reader import read_run

DOMAIN_ID = "39"  # this file's graph only (conftest's graphs use 40 and up)
RUN_DIR = Path(tempfile.mkdtemp(prefix="sma-launch-test-")) / "run"
RUN_TIMEOUT_S = 600


@pytest.mark.launch_test
def generate_test_description() -> LaunchDescription:
    launch_file = Path(get_package_share_directory("sma_bringup")) / "launch" / "sim_mpc.launch.py"
    beam = IncludeLaunchDescription(PythonLaunchDescriptionSource(str(launch_file)),
                                    launch_arguments={"scenario": "paper-simulation", "bag": str(RUN_DIR)}.items())
    return LaunchDescription([SetEnvironmentVariable("ROS_DOMAIN_ID", DOMAIN_ID), beam,
                              launch_testing.actions.ReadyToTest()])


class TestTheClosedLoop(unittest.TestCase):
    def test_the_simulator_runs_the_whole_scenario(self, proc_output) -> None:
        proc_output.assertWaitFor("paper-simulation: 3000 ticks, lockstep, closed loop", timeout=120, stream="stderr")
        proc_output.assertWaitFor("run complete: 3000 ticks", timeout=RUN_TIMEOUT_S, stream="stderr")


@launch_testing.post_shutdown_test()
class TestAfterTheRun(unittest.TestCase):
    def test_every_process_exits_cleanly(self, proc_info) -> None:
        launch_testing.asserts.assertExitCodes(proc_info)

    def test_the_bag_holds_every_sample_and_ends_with_0_v(self) -> None:
        bag = read_run(RUN_DIR / "closed_loop")
        deflection, commands = bag.get("tip_deflection"), bag.get("voltage_command")
        assert deflection is not None and commands is not None
        assert len(deflection) == 3000
        assert commands.fields["voltage"][-1] == 0.0  # the MPC's 0 V on stopping

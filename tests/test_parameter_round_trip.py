"""`ros2 param dump` of each node, then `ros2 param load` of that file, with the real upstream tools:
every parameter that may change takes its dumped value back (5e-06, 1e-09 and nan included, which
upstream reads back as strings, rclpy#1672); only the read-only ones are refused. And the same
texts through rclpy's own parameter service, which runs wherever rclpy does."""

import shutil
import subprocess
import time

import pytest
from rclpy.parameter import Parameter

from sma_common.executables import executable
from sma_hardware_bridge.calibration import virtual_rig_calibration, with_new_key
from sma_testing.graph import ros_graph

NODES = {"mpc_node": ("sma_mpc_controller", "mpc_node"), "plant_sim": ("sma_plant_sim", "plant_sim_node"),
         "hardware_bridge": ("sma_hardware_bridge", "hardware_bridge_node")}
needs_ros2cli = pytest.mark.skipif(shutil.which("ros2") is None, reason="ros2cli is not installed here")


def ros2(env, *arguments):
    return subprocess.run(["ros2", *arguments], env=env, capture_output=True, text=True, timeout=120)


@needs_ros2cli
@pytest.mark.parametrize("name", sorted(NODES))
def test_param_load_of_the_nodes_own_dump_refuses_only_read_only_parameters(ros_env, tmp_path, name):
    package, command = NODES[name]
    arguments = (["-p", f"calibration_file:={with_new_key(virtual_rig_calibration(), tmp_path)}"]
                 if name == "hardware_bridge" else [])
    node = subprocess.Popen([executable(package, command), "--ros-args", *arguments], env=ros_env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 60.0
        while (dumped := ros2(ros_env, "param", "dump", f"/{name}")).returncode != 0:
            assert time.monotonic() < deadline and node.poll() is None, dumped.stderr + (node.stderr.read()
                                                                                         if node.poll() else "")
            time.sleep(0.5)  # until the node's parameter services are discovered; the CLI has no wait
        dump = tmp_path / "dump.yaml"
        dump.write_text(dumped.stdout)
        loaded = ros2(ros_env, "param", "load", f"/{name}", str(dump))
        refused = [line for line in loaded.stderr.splitlines() if "failed" in line]
        assert refused and all("read-only" in line for line in refused), loaded.stderr
        assert "successful" in loaded.stdout, loaded.stdout
    finally:
        node.terminate()
        node.wait(timeout=60)


def test_a_double_parameter_takes_the_text_of_a_number_and_nothing_else(ros_env):
    from sma_mpc_controller.mpc_node import MpcNode

    with ros_graph(int(ros_env["ROS_DOMAIN_ID"])) as (context, _executor, add):
        node = add(MpcNode(context=context))
        results = node.set_parameters([Parameter("input_weight", value="2e-09"),
                                       Parameter("power_max_w", value="nan")])
        assert all(result.successful for result in results), results
        assert node.get_parameter("input_weight").value == 2e-09
        for text in ("two", "1e-9; rm", "0x10"):
            result = node.set_parameters([Parameter("input_weight", value=text)])[0]
            assert not result.successful and "type" in result.reason.lower(), (text, result.reason)
        assert node.get_parameter("input_weight").value == 2e-09

"""Launch files and parameter YAMLs stay correct: the YAMLs name only declared parameters with
values the nodes accept (always checked), and the launch files load (where `launch` is installed)."""

import importlib.util
from pathlib import Path

import pytest
import yaml
from rclpy.parameter import Parameter

from sma_testing.graph import ros_graph

WORKSPACE = Path(__file__).resolve().parent.parent
PARAMETER_FILES = {
    "mpc_node": WORKSPACE / "src/sma_mpc_controller/config/mpc_node.yaml",
    "plant_sim": WORKSPACE / "src/sma_plant_sim/config/plant_sim.yaml",
}
LAUNCH_FILES = sorted((WORKSPACE / "src/sma_bringup/launch").glob("*.launch.py"))


@pytest.fixture
def context(ros_env):
    with ros_graph(int(ros_env["ROS_DOMAIN_ID"])) as graph:
        yield graph.context


def node_class(name):
    if name == "mpc_node":
        from sma_mpc_controller.mpc_node import MpcNode
        return MpcNode
    from sma_plant_sim.plant_sim_node import PlantSimNode
    return PlantSimNode


@pytest.mark.parametrize("name", sorted(PARAMETER_FILES))
def test_parameter_file_names_only_declared_parameters_with_accepted_values(name, context):
    values = yaml.safe_load(PARAMETER_FILES[name].read_text())["/**"]["ros__parameters"]
    overrides = [Parameter(key, value=value) for key, value in values.items()]
    node = node_class(name)(context=context, parameter_overrides=overrides)
    try:
        for key, value in values.items():
            assert node.has_parameter(key), f"{PARAMETER_FILES[name].name}: {key} is not a parameter of {name}"
            assert node.get_parameter(key).value == value
    finally:
        node.destroy_node()


def test_launch_files_load_where_launch_is_installed():
    if importlib.util.find_spec("launch") is None or importlib.util.find_spec("launch_ros") is None:
        pytest.skip("launch and launch_ros are not installed here (no PyPI wheels): the launch files are "
                    "checked on a full ROS 2 Jazzy install")
    from launch import LaunchContext, LaunchDescription
    from launch.launch_description_sources import PythonLaunchDescriptionSource

    assert LAUNCH_FILES
    for path in LAUNCH_FILES:
        description = PythonLaunchDescriptionSource(str(path)).get_launch_description(LaunchContext())
        assert isinstance(description, LaunchDescription)
        arguments = {a.name for a in description.get_launch_arguments()}
        assert "scenario" in arguments and "namespace" in arguments


@pytest.mark.parametrize(("text", "said"), [
    ("voltage_max_v: 6", "voltage_max_v: must be a double (6.0, not 6)"),
    ("horizon: -3", "horizon: must be within 1 .. 200"),
    ("scenario: 5", "scenario: must be a string"),
])
def test_a_parameter_file_with_a_wrong_type_or_range_is_one_line_naming_the_parameter_and_file(
        ros_env, tmp_path, text, said):
    import subprocess

    from sma_common.executables import executable

    path = tmp_path / "bad.yaml"
    path.write_text(f"mpc_node:\n  ros__parameters:\n    {text}\n")
    result = subprocess.run([executable("sma_mpc_controller", "mpc_node"), "--ros-args", "--params-file", str(path)],
                            env=ros_env, capture_output=True, text=True, timeout=120)
    assert result.returncode == 2, result.stderr
    assert result.stderr.strip() == f"mpc_node: {said} (given by --params-file {path})"


@pytest.mark.parametrize("name", sorted(PARAMETER_FILES))
def test_a_node_composed_in_a_host_process_raises_the_projects_error_not_an_exit(name, context):
    """A bad parameter in a host's own executor: NodeConfigError, which the host may catch; the
    process and its other nodes live on."""
    from sma_common.parameters import NodeConfigError

    with pytest.raises(NodeConfigError, match=rf"^{name}: scenario: .*no-such-scenario"):
        node_class(name)(context=context, parameter_overrides=[Parameter("scenario", value="no-such-scenario")])
    node = node_class(name)(context=context)  # the same context: nothing was torn down
    node.destroy_node()


def test_the_mpc_composed_in_a_hosts_executor_with_its_own_name_namespace_and_parameters(context):
    """As docs/nodes.md shows: the host names it, puts it in a namespace, sets its parameters and
    drives its lifecycle; its topics are the namespace's, its 0 V goes out as it stops."""
    import time

    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.lifecycle import TransitionCallbackReturn

    from sma_common import topics
    from sma_interfaces.msg import VoltageCommand
    from sma_mpc_controller.mpc_node import MpcNode

    executor = SingleThreadedExecutor(context=context)
    mpc = MpcNode(name="arm_damper", namespace="beam2", context=context,
                  parameter_overrides=[Parameter("scenario", value="paper-experiment"),
                                       Parameter("horizon", value=12)])
    try:
        executor.add_node(mpc)
        assert mpc.get_fully_qualified_name() == "/beam2/arm_damper"
        assert mpc.get_parameter("horizon").value == 12 and mpc.config.scenario.name == "paper-experiment"
        assert mpc.trigger_configure() == TransitionCallbackReturn.SUCCESS
        assert mpc.trigger_activate() == TransitionCallbackReturn.SUCCESS
        published = {name for name, _types in mpc.get_publisher_names_and_types_by_node("arm_damper", "/beam2")}
        assert {"/beam2/voltage_command", "/beam2/mpc_diagnostics", "/beam2/mpc_settings"} <= published
        host = rclpy.create_node("host", context=context)
        executor.add_node(host)
        commands = []
        host.create_subscription(VoltageCommand, "/beam2/voltage_command", commands.append, topics.STREAM_QOS)
        deadline = time.monotonic() + 30.0
        while mpc.count_subscribers("/beam2/voltage_command") == 0:
            executor.spin_once(timeout_sec=0.1)  # until the MPC's publisher has matched the host
            assert time.monotonic() < deadline
        mpc.stop_safely()
        while not commands:
            executor.spin_once(timeout_sec=0.1)
            assert time.monotonic() < deadline, "no 0 V from the composed MPC as it stopped"
        assert commands[-1].voltage == 0.0
    finally:
        executor.shutdown()
        mpc.destroy_node()

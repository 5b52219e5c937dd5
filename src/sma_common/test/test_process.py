"""configure_middleware: loopback discovery and the project's Fast DDS profile, each only where the
user has not chosen (the profile's effect, a writer's quicker acknowledgements, is a time: it is
measured by `sma run`'s phases, not asserted here)."""

import os
import subprocess
import sys
import xml.etree.ElementTree as ET

import pytest

from sma_common.process import DISCOVERY_RANGE, FASTDDS_PROFILE, FASTDDS_PROFILE_VARIABLES, configure_middleware

NAMESPACE = "{http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles}"


@pytest.fixture
def clean_environment(monkeypatch):
    for name in (DISCOVERY_RANGE, *FASTDDS_PROFILE_VARIABLES):
        monkeypatch.delenv(name, raising=False)


def test_without_a_choice_of_the_users_both_are_set(clean_environment):
    configure_middleware()
    assert os.environ[DISCOVERY_RANGE] == "LOCALHOST"
    for name in FASTDDS_PROFILE_VARIABLES:
        assert os.environ[name] == str(FASTDDS_PROFILE)


@pytest.mark.parametrize("variable", FASTDDS_PROFILE_VARIABLES)
def test_a_profile_file_of_the_users_is_kept_and_ours_not_added(clean_environment, monkeypatch, variable):
    monkeypatch.setenv(variable, "/etc/their_profile.xml")
    monkeypatch.setenv(DISCOVERY_RANGE, "SUBNET")
    configure_middleware()
    assert os.environ[variable] == "/etc/their_profile.xml"
    assert os.environ[DISCOVERY_RANGE] == "SUBNET"
    other = next(name for name in FASTDDS_PROFILE_VARIABLES if name != variable)
    assert other not in os.environ


def test_the_profile_sets_a_default_writer_heartbeat_below_a_second():
    root = ET.parse(FASTDDS_PROFILE).getroot()
    writers = root.findall(f"{NAMESPACE}profiles/{NAMESPACE}data_writer")
    assert [w.get("is_default_profile") for w in writers] == ["true"]
    period = writers[0].find(f"{NAMESPACE}times/{NAMESPACE}heartbeatPeriod")
    seconds = int(period.findtext(f"{NAMESPACE}sec")) + int(period.findtext(f"{NAMESPACE}nanosec")) * 1e-9
    assert 0 < seconds < 1.0


def test_fast_dds_reads_the_profile_without_a_parse_error(clean_environment):
    # Fast DDS reports a profile it cannot parse on stderr and carries on with its defaults.
    code = ("from sma_common.process import ros_process\n"
            "from rclpy.node import Node\n"
            "from builtin_interfaces.msg import Time\n"
            "with ros_process():\n"
            "    Node('profile_probe').create_publisher(Time, 'profile_probe', 10)\n")
    env = {**os.environ, "ROS_DOMAIN_ID": "29"}
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120)
    assert result.returncode == 0, result.stderr
    assert "XMLPARSER" not in result.stderr and "Error" not in result.stderr, result.stderr


NODE_PROCESS = """
from sma_common.process import ros_process
with ros_process(exiting=True) as stop:
    print('up', flush=True)
    print('stopped by SIGTERM' if stop.wait(60) else 'never stopped', flush=True)
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="a parent-death signal is Linux's")
def test_a_node_process_whose_launcher_is_killed_is_stopped_as_by_sigterm():
    """The launcher killed -9 (nothing it could forward): its node process is told by the kernel."""
    launcher = subprocess.Popen([sys.executable, "-c", "import subprocess, sys; "
                                 f"subprocess.run([sys.executable, '-c', {NODE_PROCESS!r}])"],
                                stdout=subprocess.PIPE, text=True, env={**os.environ, "ROS_DOMAIN_ID": "13"})
    assert launcher.stdout.readline().strip() == "up"  # waits on the node's own output
    launcher.kill()
    launcher.wait()
    assert launcher.stdout.readline().strip() == "stopped by SIGTERM"  # the pipe is the node's now


NESTED_SIGNAL = """
import signal
from sma_common.process import ros_process
with ros_process(exiting=True) as stop:
    handler = signal.getsignal(signal.SIGTERM)
    handler(signal.SIGTERM, None)
    # A second signal whose handler runs while the first one's stop.set() holds the event's lock.
    with stop._cond:
        handler(signal.SIGTERM, None)
print('stopped once', stop.is_set(), flush=True)
"""


def test_a_signal_handled_inside_the_handling_of_another_does_not_hang_the_process():
    """A second signal's handler may run inside the first one's (Python runs handlers between
    bytecodes): it must not wait for the lock the outer one holds. A recorder hung so, for good,
    after launch's SIGINT and the kernel's SIGTERM."""
    result = subprocess.run([sys.executable, "-c", NESTED_SIGNAL], capture_output=True, text=True, timeout=60,
                            env={**os.environ, "ROS_DOMAIN_ID": "13"})
    assert result.returncode == 0 and result.stdout.strip() == "stopped once True", result.stderr

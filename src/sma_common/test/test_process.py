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

"""System tests: the real executables on a real DDS graph on loopback, each graph on its own domain."""

import itertools
import os
import subprocess
from pathlib import Path

import pytest

# Domains 40..99 belong to these tests (sma_interfaces uses 11, sma_mpc_controller 21).
_domains = itertools.count(40)
RUN_TIMEOUT_S = 600


@pytest.fixture
def ros_env() -> dict[str, str]:
    """The environment for one graph: its own ROS_DOMAIN_ID, discovery on loopback only."""
    env = dict(os.environ)
    env["ROS_DOMAIN_ID"] = str(next(_domains))
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    return env


def sma(*args: str, env: dict[str, str], timeout: float = RUN_TIMEOUT_S) -> subprocess.CompletedProcess[str]:
    return subprocess.run(["sma", *args], env=env, capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="session")
def paper_simulation_run(tmp_path_factory) -> Path:
    """One `sma run paper-simulation`, shared by the tests that only read its results."""
    out = tmp_path_factory.mktemp("runs") / "paper-simulation"
    env = dict(os.environ, ROS_DOMAIN_ID=str(next(_domains)))
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    result = sma("run", "paper-simulation", "--out", str(out), env=env)
    assert result.returncode == 0, result.stdout + result.stderr
    (out / "stdout.txt").write_text(result.stdout)
    return out

"""The workspace is ruff-clean, and every Python package of src is mypy-clean (strict), as CI requires."""

import subprocess
import sys
from pathlib import Path

WORKSPACE = Path(__file__).resolve().parent.parent
PACKAGES = ["src/sma_beam_model/sma_beam_model", "src/sma_common/sma_common",
            "src/sma_mpc_controller/sma_mpc_controller", "src/sma_plant_sim/sma_plant_sim",
            "src/sma_bringup/sma_bringup", "src/sma_hardware_bridge/sma_hardware_bridge",
            "src/sma_recording/sma_recording", "src/sma_cli/sma_cli", "src/sma_testing/sma_testing",
            "src/sma_benchmarks/sma_benchmarks", "src/sma_live_view/sma_live_view"]


def run(*command: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", *command], cwd=WORKSPACE, capture_output=True, text=True,
                          timeout=600)


def test_ruff_finds_nothing_in_the_workspace():
    result = run("ruff", "check", "--no-cache", "src", "tests")
    assert result.returncode == 0, result.stdout + result.stderr


def test_mypy_strict_passes_on_every_package_nodes_included():
    result = run("mypy", "--cache-dir", str(WORKSPACE / "build" / ".mypy_cache"), *PACKAGES)
    assert result.returncode == 0, result.stdout + result.stderr

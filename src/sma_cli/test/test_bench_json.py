"""`sma bench --json` prints valid JSON on stdout, whatever the solver libraries print from C."""

import json
import subprocess
import sys


def test_bench_json_is_valid_json_with_osqp():
    # Once the vibration has died away OSQP prints "Polishing not needed" on about every other tick.
    result = subprocess.run([sys.executable, "-c", "import sys; from sma_cli.main import main; "
                             "sys.exit(main(['bench', '--scenario', 'paper-experiment', '--solver', 'osqp', "
                             "'--json']))"], capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr
    (entry,) = json.loads(result.stdout)
    assert entry["solver"] == "osqp" and entry["ticks"] == 30000
    assert "Polishing not needed" in result.stderr  # still shown, where it does no harm
